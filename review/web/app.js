// reasonnavi review page. Plain modern JS, no dependencies, served by `reasonnavi review`.
// Every piece of data from the bundle (room names, goal texts, reasoning) is inserted with
// textContent or as attribute values through the DOM API, never as HTML.
'use strict';

const state = {
  session: null,      // {csrf_token}
  status: null,       // /api/status
  maps: [],
  mapId: null,
  map: null,          // /api/maps/{id}
  goals: [],          // /api/maps/{id}/goals .goals
  audit: [],
  planImage: null,
  view: { scale: 1, tx: 0, ty: 0 },   // screen = scale * (x, -y) + (tx, ty)
  selectedRoom: null,
  selectedGoal: null,
  picking: null,      // {decision} while choosing an override node
  drawnRooms: 0,
};
window.__review = state;

// ---------------------------------------------------------------- helpers

function $(id) { return document.getElementById(id); }

// el('div', {class: 'x', onclick: f}, 'text', child) — strings become text nodes.
function el(tag, attrs, ...children) {
  const node = document.createElement(tag);
  for (const [key, value] of Object.entries(attrs || {})) {
    if (value === undefined || value === null || value === false) continue;
    if (key.startsWith('on')) node.addEventListener(key.slice(2), value);
    else if (key === 'class') node.className = value;
    else if (key === 'dataset') Object.assign(node.dataset, value);
    else if (key === 'style') Object.assign(node.style, value);  // CSSOM: allowed by the CSP
    else node.setAttribute(key, value === true ? '' : String(value));
  }
  for (const child of children.flat()) {
    if (child === undefined || child === null || child === false) continue;
    node.append(child instanceof Node ? child : document.createTextNode(String(child)));
  }
  return node;
}

function toast(message, isError) {
  const t = $('toast');
  t.textContent = message;
  t.className = 'show' + (isError ? ' error' : '');
  clearTimeout(toast.timer);
  toast.timer = setTimeout(() => { t.className = ''; }, isError ? 6000 : 2500);
}

async function getJson(url) {
  const response = await fetch(url, { credentials: 'same-origin' });
  const body = await response.json().catch(() => null);
  if (!response.ok) {
    const message = body && body.error ? body.error.message : `HTTP ${response.status}`;
    throw new Error(message);
  }
  return body;
}

async function postJson(url, payload) {
  const response = await fetch(url, {
    method: 'POST',
    credentials: 'same-origin',
    headers: { 'Content-Type': 'application/json', 'X-CSRF-Token': state.session.csrf_token },
    body: JSON.stringify(payload),
  });
  const body = await response.json().catch(() => null);
  if (!response.ok) {
    const message = body && body.error ? body.error.message : `HTTP ${response.status}`;
    throw new Error(message);
  }
  return body;
}

// Golden-angle hues: neighbours by number get clearly different colours.
function roomColor(number, alpha) {
  const hue = (number * 137.508) % 360;
  return `hsla(${hue.toFixed(1)}, 70%, 62%, ${alpha})`;
}

function roomById(id) {
  if (!state.map) return null;
  return state.map.rooms.find((r) => r.id === id) || null;
}

function roomLabel(room) {
  if (!room) return '—';
  return room.name ? `${room.number} ${room.name}` : `${room.number}`;
}

function fmt(value, digits) {
  return typeof value === 'number' ? value.toFixed(digits) : '—';
}

// ---------------------------------------------------------------- canvas

const canvas = $('map');
const ctx = canvas.getContext('2d');

function worldToScreen(x, y) {
  const v = state.view;
  return [v.scale * x + v.tx, -v.scale * y + v.ty];
}
function screenToWorld(sx, sy) {
  const v = state.view;
  return [(sx - v.tx) / v.scale, -(sy - v.ty) / v.scale];
}

function resizeCanvas() {
  const ratio = window.devicePixelRatio || 1;
  const rect = canvas.getBoundingClientRect();
  canvas.width = Math.max(1, Math.round(rect.width * ratio));
  canvas.height = Math.max(1, Math.round(rect.height * ratio));
}

function fitView() {
  if (!state.map) return;
  const f = state.map.frame;
  const rect = canvas.getBoundingClientRect();
  const w = f.cols * f.resolution_m;
  const h = f.rows * f.resolution_m;
  const scale = 0.95 * Math.min(rect.width / w, rect.height / h);
  state.view.scale = scale;
  state.view.tx = (rect.width - scale * w) / 2 - scale * f.origin.x;
  state.view.ty = (rect.height + scale * h) / 2 + scale * f.origin.y;
  draw();
}

function tracePolygon(points) {
  points.forEach(([x, y], i) => {
    const [sx, sy] = worldToScreen(x, y);
    if (i === 0) ctx.moveTo(sx, sy); else ctx.lineTo(sx, sy);
  });
  ctx.closePath();
}

function draw() {
  const ratio = window.devicePixelRatio || 1;
  ctx.setTransform(1, 0, 0, 1, 0, 0);
  ctx.fillStyle = '#e9ecf1';
  ctx.fillRect(0, 0, canvas.width, canvas.height);
  state.drawnRooms = 0;
  if (!state.map) { canvas.dataset.drawnRooms = '0'; return; }
  ctx.setTransform(ratio, 0, 0, ratio, 0, 0);
  const v = state.view;

  if ($('show-plan').checked && state.planImage) {
    // screen = S * M * [u, v, 1] with M the plan's pixel-to-world transform.
    const m = state.map.plan.pixel_to_world;
    ctx.save();
    ctx.setTransform(ratio * v.scale * m[0], -ratio * v.scale * m[3],
                     ratio * v.scale * m[1], -ratio * v.scale * m[4],
                     ratio * (v.scale * m[2] + v.tx), ratio * (-v.scale * m[5] + v.ty));
    ctx.imageSmoothingEnabled = v.scale * Math.abs(m[0]) < 2;
    ctx.globalAlpha = 0.85;
    ctx.drawImage(state.planImage, 0, 0);
    ctx.restore();
  }

  // Rooms: filled polygons (holes cut with the even-odd rule), outlined.
  const live = state.map.rooms.filter((r) => r.merged_into === null);
  for (const room of live) {
    ctx.beginPath();
    tracePolygon(room.outer);
    for (const hole of room.holes) tracePolygon(hole);
    const selected = state.selectedRoom === room.id;
    ctx.fillStyle = roomColor(room.number, selected ? 0.6 : 0.38);
    ctx.fill('evenodd');
    ctx.lineWidth = selected ? 3 : 1.2;
    ctx.strokeStyle = selected ? '#1c2330' : 'rgba(28,35,48,.55)';
    ctx.stroke();
    state.drawnRooms += 1;
  }
  // Polygons of rooms merged into another are drawn in the colour of the room that kept them.
  for (const room of state.map.rooms.filter((r) => r.merged_into !== null)) {
    const keeper = roomById(room.merged_into);
    ctx.beginPath();
    tracePolygon(room.outer);
    for (const hole of room.holes) tracePolygon(hole);
    ctx.fillStyle = roomColor(keeper ? keeper.number : room.number, 0.38);
    ctx.fill('evenodd');
    ctx.setLineDash([4, 4]);
    ctx.strokeStyle = 'rgba(28,35,48,.35)';
    ctx.stroke();
    ctx.setLineDash([]);
  }

  if ($('show-adjacency').checked) {
    ctx.lineWidth = 2;
    for (const edge of state.map.adjacency) {
      const a = roomById(edge.a), b = roomById(edge.b);
      if (!a || !b) continue;
      const [ax, ay] = worldToScreen(...a.label_point);
      const [bx, by] = worldToScreen(...b.label_point);
      ctx.strokeStyle = 'rgba(20,20,20,.7)';
      ctx.beginPath(); ctx.moveTo(ax, ay); ctx.lineTo(bx, by); ctx.stroke();
      ctx.strokeStyle = '#ff8c00';
      ctx.lineWidth = 4;
      for (const d of edge.doors) {
        const [x1, y1] = worldToScreen(d[0], d[1]);
        const [x2, y2] = worldToScreen(d[2], d[3]);
        ctx.beginPath(); ctx.moveTo(x1, y1); ctx.lineTo(x2, y2); ctx.stroke();
      }
      ctx.lineWidth = 2;
    }
  }

  const decision = currentDecisionMarkers();
  if ($('show-nodes').checked || state.picking) {
    const radius = Math.max(2, Math.min(7, v.scale * 0.12));
    const showNumbers = v.scale > 28;
    ctx.font = '11px system-ui, sans-serif';
    ctx.textAlign = 'center';
    ctx.textBaseline = 'middle';
    for (const node of state.map.nodes) {
      const [sx, sy] = worldToScreen(node.x, node.y);
      if (sx < -10 || sy < -10 || sx > canvas.width / ratio + 10 || sy > canvas.height / ratio + 10) continue;
      ctx.beginPath();
      ctx.arc(sx, sy, state.picking ? radius + 2 : radius, 0, 2 * Math.PI);
      ctx.fillStyle = state.picking ? '#2d6cdf' : '#ffffff';
      ctx.fill();
      ctx.lineWidth = 1;
      ctx.strokeStyle = '#1c2330';
      ctx.stroke();
      if (showNumbers) {
        ctx.fillStyle = '#1c2330';
        ctx.fillText(String(node.number), sx, sy - radius - 7);
      }
    }
  }

  // Decision markers of the selected goal: candidates (blue/red), the decision, the override.
  for (const marker of decision) {
    const [sx, sy] = worldToScreen(marker.x, marker.y);
    ctx.beginPath();
    ctx.arc(sx, sy, marker.r, 0, 2 * Math.PI);
    ctx.lineWidth = 3;
    ctx.strokeStyle = marker.color;
    ctx.stroke();
    if (marker.fill) { ctx.fillStyle = marker.fill; ctx.fill(); }
  }

  // Room numbers and names on top.
  ctx.textAlign = 'center';
  ctx.textBaseline = 'middle';
  for (const room of live) {
    const [sx, sy] = worldToScreen(...room.label_point);
    ctx.font = 'bold 15px system-ui, sans-serif';
    ctx.lineWidth = 4;
    ctx.strokeStyle = 'rgba(255,255,255,.9)';
    ctx.strokeText(String(room.number), sx, sy);
    ctx.fillStyle = '#1c2330';
    ctx.fillText(String(room.number), sx, sy);
    if ($('show-names').checked && (room.name || room.type)) {
      const text = room.name || `(${room.type})`;
      ctx.font = '12px system-ui, sans-serif';
      ctx.strokeText(text, sx, sy + 15);
      ctx.fillText(text, sx, sy + 15);
    }
  }
  canvas.dataset.drawnRooms = String(state.drawnRooms);
  canvas.dataset.scale = v.scale.toFixed(3);
}

function currentDecisionMarkers() {
  const markers = [];
  const goal = state.goals.find((g) => g.id === state.selectedGoal);
  if (!goal) return markers;
  for (const d of goal.decisions) {
    for (const c of d.candidates || []) {
      if (typeof c.x === 'number') {
        markers.push({ x: c.x, y: c.y, r: 11, color: c.color === 'red' ? '#d62828' : '#1f5fd6' });
      }
    }
    if (typeof d.x === 'number') markers.push({ x: d.x, y: d.y, r: 8, color: '#111', fill: '#ffd400' });
    if (d.review && d.review.override_node !== null && d.review.override_node !== undefined) {
      const node = state.map.nodes.find((n) => n.id === d.review.override_node);
      if (node) markers.push({ x: node.x, y: node.y, r: 9, color: '#111', fill: '#19c37d' });
    }
  }
  return markers;
}

// Pan with the mouse, zoom with the wheel (about the cursor), click to select/override.
let drag = null;
canvas.addEventListener('mousedown', (e) => {
  drag = { x: e.clientX, y: e.clientY, tx: state.view.tx, ty: state.view.ty, moved: false };
});
window.addEventListener('mousemove', (e) => {
  const rect = canvas.getBoundingClientRect();
  const [wx, wy] = screenToWorld(e.clientX - rect.left, e.clientY - rect.top);
  $('cursor').textContent = state.map ? `x ${wx.toFixed(2)} m, y ${wy.toFixed(2)} m` : '';
  if (!drag) return;
  const dx = e.clientX - drag.x, dy = e.clientY - drag.y;
  if (Math.abs(dx) + Math.abs(dy) > 3) drag.moved = true;
  if (drag.moved) {
    state.view.tx = drag.tx + dx;
    state.view.ty = drag.ty + dy;
    draw();
  }
});
window.addEventListener('mouseup', (e) => {
  if (!drag) return;
  const wasClick = !drag.moved;
  drag = null;
  if (wasClick && e.target === canvas) onCanvasClick(e);
});
canvas.addEventListener('wheel', (e) => {
  e.preventDefault();
  const rect = canvas.getBoundingClientRect();
  zoomAbout(e.clientX - rect.left, e.clientY - rect.top, Math.exp(-e.deltaY * 0.0015));
}, { passive: false });

function zoomAbout(sx, sy, factor) {
  const v = state.view;
  const next = Math.min(2000, Math.max(0.05, v.scale * factor));
  const k = next / v.scale;
  v.tx = sx - k * (sx - v.tx);
  v.ty = sy - k * (sy - v.ty);
  v.scale = next;
  draw();
}

function nearestNode(wx, wy, maxScreenPx) {
  let best = null, bestD = Infinity;
  for (const node of state.map.nodes) {
    const d = Math.hypot(node.x - wx, node.y - wy);
    if (d < bestD) { bestD = d; best = node; }
  }
  return best && bestD * state.view.scale <= maxScreenPx ? best : null;
}

function roomAt(wx, wy) {
  const inside = (poly) => {
    let hit = false;
    for (let i = 0, j = poly.length - 1; i < poly.length; j = i++) {
      const [xi, yi] = poly[i], [xj, yj] = poly[j];
      if ((yi > wy) !== (yj > wy) && wx < ((xj - xi) * (wy - yi)) / (yj - yi) + xi) hit = !hit;
    }
    return hit;
  };
  for (const room of state.map.rooms) {
    if (inside(room.outer) && !room.holes.some(inside)) {
      return room.merged_into !== null ? roomById(room.merged_into) : room;
    }
  }
  return null;
}

async function onCanvasClick(e) {
  if (!state.map) return;
  const rect = canvas.getBoundingClientRect();
  const [wx, wy] = screenToWorld(e.clientX - rect.left, e.clientY - rect.top);
  if (state.picking) {
    const node = nearestNode(wx, wy, 18);
    if (!node) { toast('No node there: click on a node (blue dot).', true); return; }
    const decision = state.picking.decision;
    setPicking(null);
    try {
      await postJson(`/api/decisions/${decision}/override`, { node: node.id });
      toast(`Decision ${decision} overridden with node ${node.number} of room ${roomLabel(roomById(node.room))}`);
      await loadGoals();
      await loadAudit();
    } catch (err) {
      toast(`Override failed: ${err.message}`, true);
    }
    return;
  }
  const room = roomAt(wx, wy);
  selectRoom(room ? room.id : null);
}

function setPicking(picking) {
  state.picking = picking;
  canvas.classList.toggle('picking', !!picking);
  const mode = $('mode');
  mode.hidden = !picking;
  mode.textContent = picking ? `Click a node to override decision ${picking.decision} (Esc cancels)` : '';
  draw();
}
window.addEventListener('keydown', (e) => { if (e.key === 'Escape' && state.picking) setPicking(null); });

// ---------------------------------------------------------------- rooms tab

function renderRooms() {
  const list = $('room-list');
  list.replaceChildren();
  const keep = $('merge-keep'), absorb = $('merge-absorb');
  keep.replaceChildren(); absorb.replaceChildren();
  if (!state.map) return;
  const nodeCount = new Map();
  for (const n of state.map.nodes) nodeCount.set(n.room, (nodeCount.get(n.room) || 0) + 1);
  for (const room of state.map.rooms) {
    const merged = room.merged_into !== null;
    const item = el('li', {
      class: state.selectedRoom === room.id ? 'selected' : '',
      dataset: { room: String(room.id) },
      onclick: () => selectRoom(room.id),
    },
    el('span', { class: 'swatch', style: { background: roomColor(room.number, 0.9) } }),
    el('b', {}, String(room.number)), ' ',
    el('span', { class: 'room-name' }, room.name || '(unnamed)'),
    room.type ? el('span', { class: 'badge' }, room.type) : null,
    merged ? el('span', { class: 'badge stale' }, `merged into ${roomLabel(roomById(room.merged_into))}`) : null,
    el('span', { class: 'muted' }, ` ${fmt(room.area_m2, 1)} m², ${nodeCount.get(room.id) || 0} nodes`));
    list.append(item);
    if (!merged) {
      keep.append(el('option', { value: room.id }, roomLabel(room)));
      absorb.append(el('option', { value: room.id }, roomLabel(room)));
    }
  }
  if (absorb.options.length > 1) absorb.selectedIndex = 1;
  renderRoomDetail();
}

function renderRoomDetail() {
  const box = $('room-detail');
  box.replaceChildren();
  const room = roomById(state.selectedRoom);
  if (!room) {
    box.append(el('p', { class: 'muted' }, 'Click a room on the map or in the list to edit it.'));
    return;
  }
  const readOnly = !state.status || !state.status.writable;
  const name = el('input', { type: 'text', id: 'room-name', value: room.name, maxlength: 200, disabled: readOnly });
  const type = el('input', { type: 'text', id: 'room-type', value: room.type, maxlength: 100,
                             list: 'room-types', disabled: readOnly });
  const types = el('datalist', { id: 'room-types' },
    ['bedroom', 'bathroom', 'kitchen', 'living room', 'dining room', 'office', 'hallway',
     'corridor', 'storage', 'laundry', 'garage', 'stairs', 'lobby', 'meeting room']
      .map((t) => el('option', { value: t })));
  const save = el('button', {
    id: 'room-save', disabled: readOnly,
    onclick: async () => {
      try {
        await postJson(`/api/maps/${state.mapId}/rooms/${room.id}`, { name: name.value, type: type.value });
        toast(`Room ${room.number} saved`);
        await reloadMap(false);
      } catch (err) { toast(`Saving room ${room.number} failed: ${err.message}`, true); }
    },
  }, 'Save');
  const note = el('textarea', { id: 'room-note', rows: 2, maxlength: 4000, disabled: readOnly });
  const addNote = el('button', {
    disabled: readOnly,
    onclick: async () => {
      try {
        await postJson('/api/notes', { map: state.mapId, target: 'room', id: room.id, text: note.value });
        note.value = '';
        toast('Note added');
        await loadAudit();
      } catch (err) { toast(`Note failed: ${err.message}`, true); }
    },
  }, 'Add note');
  box.append(el('div', { class: 'card' },
    el('h3', {}, `Room ${room.number}`),
    el('div', { class: 'row' }, el('label', { for: 'room-name' }, 'Name'), name),
    el('div', { class: 'row' }, el('label', { for: 'room-type' }, 'Type'), type, types, save),
    el('dl', { class: 'kv' },
      el('dt', {}, 'area'), el('dd', {}, `${fmt(room.area_m2, 2)} m²`),
      el('dt', {}, 'label point'), el('dd', {}, `${fmt(room.label_point[0], 2)}, ${fmt(room.label_point[1], 2)} m`),
      el('dt', {}, 'neighbours'), el('dd', {}, state.map.adjacency
        .filter((a) => a.a === room.id || a.b === room.id)
        .map((a) => roomLabel(roomById(a.a === room.id ? a.b : a.a)) +
             ` (${fmt(a.shared_boundary_m, 1)} m${a.doors.length ? `, ${a.doors.length} door` : ''})`)
        .join('; ') || '—')),
    el('div', { class: 'row' }, note, addNote)));
}

function selectRoom(id) {
  state.selectedRoom = id;
  renderRooms();
  draw();
}

$('merge-go').addEventListener('click', async () => {
  const keep = Number($('merge-keep').value), absorb = Number($('merge-absorb').value);
  if (keep === absorb) { toast('Choose two different rooms', true); return; }
  try {
    const result = await postJson(`/api/maps/${state.mapId}/merge`, { keep, absorb });
    toast(`Merged; ${result.nodes_reassigned} nodes re-assigned, ${result.decisions_marked} decisions need re-reasoning`);
    state.selectedRoom = keep;
    await reloadMap(false);
  } catch (err) { toast(`Merge failed: ${err.message}`, true); }
});

// ---------------------------------------------------------------- goals tab

function renderGoals() {
  const list = $('goal-list');
  list.replaceChildren();
  if (state.goals.length === 0) {
    list.append(el('li', { class: 'muted' }, 'No goals with decisions for this floor yet ' +
      '(run `reasonnavi reason`).'));
  }
  for (const goal of state.goals) {
    const d = goal.decisions[0];
    const badges = [];
    if (goal.decisions.some((x) => x.baseline)) badges.push(el('span', { class: 'badge baseline' }, 'built-in baseline'));
    if (goal.decisions.some((x) => x.stale)) badges.push(el('span', { class: 'badge stale' }, 'needs re-reasoning'));
    if (goal.decisions.some((x) => x.review && x.review.verdict)) {
      const v = goal.decisions.find((x) => x.review && x.review.verdict).review.verdict;
      badges.push(el('span', { class: `badge ${v}` }, v === 'approve' ? 'approved' : 'rejected'));
    }
    if (goal.decisions.some((x) => x.review && x.review.override_node !== null)) badges.push(el('span', { class: 'badge override' }, 'overridden'));
    if (d && d.status !== 'ok') badges.push(el('span', { class: 'badge failed' }, d.status));
    list.append(el('li', {
      class: state.selectedGoal === goal.id ? 'selected' : '',
      dataset: { goal: String(goal.id) },
      onclick: () => { state.selectedGoal = goal.id; renderGoals(); draw(); },
    }, el('span', { class: 'badge' }, goal.kind), ' ', el('span', { class: 'goal-text' }, goalLabel(goal)),
    ...badges));
  }
  renderGoalDetail();
}

// What the goal is looked up by: an object goal's category, a text goal's description, an
// image goal's image (hash prefix; its category is only a hint).
function goalLabel(goal) {
  if (goal.kind !== 'image') return goal.text;
  const hint = goal.category ? ` (category ${goal.category})` : '';
  return `image ${(goal.image_sha256 || '').slice(0, 12)}${hint}`;
}

function renderGoalDetail() {
  const box = $('goal-detail');
  box.replaceChildren();
  const goal = state.goals.find((g) => g.id === state.selectedGoal);
  if (!goal) return;
  box.append(el('h3', {}, 'Goal: ', el('span', { class: 'goal-text' }, goalLabel(goal))));
  if (goal.image_url) box.append(el('div', { class: 'images' }, el('img', { src: goal.image_url, alt: 'goal image' })));
  for (const d of goal.decisions) box.append(renderDecision(d));
}

function renderDecision(d) {
  const readOnly = !state.status || !state.status.writable;
  const room = roomById(d.room);
  const node = state.map.nodes.find((n) => n.id === d.node);
  const review = d.review || {};
  const overrideNode = review.override_node !== null && review.override_node !== undefined
    ? state.map.nodes.find((n) => n.id === review.override_node) : null;
  const verdict = (v) => async () => {
    try {
      await postJson(`/api/decisions/${d.id}/verdict`, { verdict: v });
      toast(`Decision ${d.id} ${v === 'approve' ? 'approved' : 'rejected'}`);
      await loadGoals(); await loadAudit();
    } catch (err) { toast(`Verdict failed: ${err.message}`, true); }
  };
  const note = el('textarea', { rows: 2, maxlength: 4000, class: 'decision-note', disabled: readOnly });
  const card = el('div', { class: 'card decision', dataset: { decision: String(d.id) } },
    el('h3', {}, `Decision ${d.id} `,
      el('span', { class: 'badge' }, d.strategy || 'two-stage'),
      d.baseline ? el('span', { class: 'badge baseline' }, 'built-in baseline (not an MLLM)') : null,
      d.status !== 'ok' ? el('span', { class: 'badge failed' }, d.status) : null,
      d.stale ? el('span', { class: 'badge stale' }, 'needs re-reasoning') : null,
      review.verdict ? el('span', { class: `badge ${review.verdict}` }, review.verdict === 'approve' ? 'approved' : 'rejected') : null,
      overrideNode ? el('span', { class: 'badge override' }, `override: node ${overrideNode.number}`) : null),
    el('dl', { class: 'kv' },
      el('dt', {}, 'models'), el('dd', {}, (d.reasoners || []).join(', ') || '—'),
      el('dt', {}, 'room'), el('dd', { class: 'decision-room' }, roomLabel(room)),
      el('dt', {}, 'node'), el('dd', { class: 'decision-node' }, node ? `${node.number} (id ${node.id})` : '—'),
      el('dt', {}, 'point'), el('dd', {}, `${fmt(d.x, 2)}, ${fmt(d.y, 2)} m`),
      el('dt', {}, 'agreed'), el('dd', {}, (d.reasoners || []).length < 2 ? '— (single reasoner)' : (d.agreed ? 'yes (judge skipped)' : 'no (judge ran)')),
      el('dt', {}, 'waypoint used'), el('dd', { class: 'decision-effective' }, d.effective ? `${d.effective.source}: ${fmt(d.effective.x, 2)}, ${fmt(d.effective.y, 2)} m` : '—'),
      el('dt', {}, 'latency'), el('dd', {}, `${(d.calls || []).reduce((s, c) => s + (c.latency_ms || 0), 0)} ms`),
      el('dt', {}, 'tokens'), el('dd', {}, `${(d.calls || []).reduce((s, c) => s + (c.tokens_in || 0), 0)} in / ${(d.calls || []).reduce((s, c) => s + (c.tokens_out || 0), 0)} out`),
      el('dt', {}, 'template'), el('dd', {}, d.template_version || '—'),
      el('dt', {}, 'created'), el('dd', {}, d.created || '—')),
    el('div', { class: 'row' },
      el('button', { class: 'approve', disabled: readOnly, onclick: verdict('approve') }, 'Approve'),
      el('button', { class: 'reject', disabled: readOnly, onclick: verdict('reject') }, 'Reject'),
      el('button', { class: 'override', disabled: readOnly,
        onclick: () => setPicking({ decision: d.id }) }, 'Override: click a node')));
  if (d.reasoning) card.append(el('details', { open: true }, el('summary', {}, 'Reasoning (raw text)'),
    el('pre', { class: 'reasoning' }, d.reasoning)));
  for (const c of d.candidates || []) {
    card.append(el('div', { class: `card candidate ${c.color}` },
      el('b', {}, c.color === 'red' ? 'RED candidate' : 'BLUE candidate'), ` ${c.model || ''}: `,
      `room ${roomLabel(roomById(c.room))}, node ${c.node_number ?? '—'}`));
  }
  if (d.judge) {
    card.append(el('div', { class: 'card judge' }, el('b', {}, 'Judge verdict: '),
      `${d.judge.model || ''} chose ${d.judge.choice || '—'}`));
  }
  for (const call of d.calls || []) card.append(renderCall(call));
  card.append(el('div', { class: 'row' }, note, el('button', {
    disabled: readOnly,
    onclick: async () => {
      try {
        await postJson('/api/notes', { map: state.mapId, target: 'decision', id: d.id, text: note.value });
        note.value = ''; toast('Note added'); await loadAudit();
      } catch (err) { toast(`Note failed: ${err.message}`, true); }
    },
  }, 'Add note')));
  return card;
}

function renderCall(c) {
  const box = el('details', { class: 'card call' },
    el('summary', {}, `${c.stage || 'call'} · ${c.model_reported || c.model_requested || c.provider || ''}`,
      c.error ? el('span', { class: 'badge failed' }, 'error') : null,
      ` · ${c.latency_ms ?? '—'} ms · ${c.tokens_in ?? '—'}/${c.tokens_out ?? '—'} tokens`),
    el('dl', { class: 'kv' },
      el('dt', {}, 'provider'), el('dd', {}, c.provider || '—'),
      el('dt', {}, 'model requested'), el('dd', {}, c.model_requested || '—'),
      el('dt', {}, 'model reported'), el('dd', {}, c.model_reported || '—'),
      el('dt', {}, 'HTTP status'), el('dd', {}, c.http_status ?? '—'),
      el('dt', {}, 'finish'), el('dd', {}, c.finish_reason || '—'),
      el('dt', {}, 'request id'), el('dd', {}, c.request_id || '—'),
      c.error ? el('dt', {}, 'error') : null, c.error ? el('dd', {}, c.error) : null));
  if ((c.images || []).length) {
    box.append(el('div', { class: 'images' }, c.images.map((img, i) => el('figure', {},
      el('a', { href: img.url, target: '_blank', rel: 'noopener' }, el('img', { src: img.url, alt: `image ${i + 1} sent`, loading: 'lazy' })),
      el('figcaption', {}, `${img.label || 'image ' + (i + 1)} · sha256 ${img.sha256.slice(0, 10)}…`)))));
  }
  if (c.prompt) box.append(el('details', {}, el('summary', {}, 'prompt'), el('pre', { class: 'reasoning' }, c.prompt)));
  if (c.response_text) box.append(el('pre', { class: 'reasoning' }, c.response_text));
  return box;
}

// ---------------------------------------------------------------- audit tab

function renderAudit() {
  const list = $('audit-list');
  list.replaceChildren();
  for (const row of state.audit) {
    list.append(el('li', { dataset: { audit: String(row.id) } },
      el('span', { class: 'muted' }, row.when), ' ', el('b', {}, row.what), ' ',
      el('span', {}, row.target), ': ',
      row.old_value !== null && row.old_value !== '' ? el('del', {}, row.old_value) : null, ' → ',
      el('span', {}, row.new_value ?? ''),
      row.note ? el('div', { class: 'muted' }, row.note) : null));
  }
  if (!state.audit.length) list.append(el('li', { class: 'muted' }, 'No edits yet.'));
}

$('map-note-go').addEventListener('click', async () => {
  try {
    await postJson('/api/notes', { map: state.mapId, target: 'map', id: state.mapId, text: $('map-note').value });
    $('map-note').value = '';
    toast('Note added');
    await loadAudit();
  } catch (err) { toast(`Note failed: ${err.message}`, true); }
});

// ---------------------------------------------------------------- loading

function showBanner(message, kind) {
  const banner = $('banner');
  banner.hidden = !message;
  banner.className = 'banner' + (kind ? ` ${kind}` : '');
  banner.textContent = message || '';
}

async function loadGoals() {
  const body = await getJson(`/api/maps/${state.mapId}/goals`);
  state.goals = body.goals;
  renderGoals();
  draw();
}

async function loadAudit() {
  const body = await getJson(`/api/maps/${state.mapId}/audit`);
  state.audit = body.audit;
  renderAudit();
}

function loadPlan(url) {
  return new Promise((resolve) => {
    const img = new Image();
    img.onload = () => resolve(img);
    img.onerror = () => resolve(null);
    img.src = url;
  });
}

async function reloadMap(refit) {
  const [map, plan] = await Promise.all([
    getJson(`/api/maps/${state.mapId}`),
    state.planImage && !refit ? Promise.resolve(state.planImage) : loadPlan(`/api/maps/${state.mapId}/plan.png`),
  ]);
  state.map = map;
  state.planImage = plan;
  $('floor-info').textContent = `${map.rooms.filter((r) => r.merged_into === null).length} rooms, ` +
    `${map.nodes.length} nodes, ${map.frame.cols}×${map.frame.rows} cells @ ${map.frame.resolution_m} m`;
  renderRooms();
  if (refit) fitView(); else draw();
  await Promise.all([loadGoals(), loadAudit()]);
}

async function selectFloor(id) {
  state.mapId = id;
  state.selectedRoom = null;
  state.selectedGoal = null;
  state.planImage = null;
  setPicking(null);
  const url = new URL(window.location.href);
  url.searchParams.set('map', String(id));
  url.searchParams.delete('token');
  history.replaceState(null, '', url);
  await reloadMap(true);
}

async function start() {
  resizeCanvas();
  try {
    state.session = await getJson('/api/session');
    state.status = await getJson('/api/status');
  } catch (err) {
    showBanner(`Cannot reach the review server: ${err.message}`);
    return;
  }
  $('bundle-path').textContent = state.status.bundle;
  if (state.status.state === 'corrupt' || state.status.state === 'unreadable') {
    showBanner(`Bundle ${state.status.state}: ${state.status.message}`);
    document.body.dataset.ready = 'error';
    return;
  }
  if (!state.status.writable) {
    showBanner(`Read-only bundle: ${state.status.message} — edits are disabled.`, 'readonly');
  }
  try {
    state.maps = (await getJson('/api/maps')).maps;
  } catch (err) {
    showBanner(`Cannot list the maps: ${err.message}`);
    document.body.dataset.ready = 'error';
    return;
  }
  const select = $('floor-select');
  select.replaceChildren(...state.maps.map((m) => el('option', { value: m.id }, `${m.name} (${m.rooms} rooms)`)));
  select.addEventListener('change', () => selectFloor(Number(select.value)).catch((err) => toast(err.message, true)));
  if (!state.maps.length) {
    showBanner('This bundle holds no maps yet (run `reasonnavi preprocess`).');
    document.body.dataset.ready = 'empty';
    return;
  }
  const wanted = Number(new URL(window.location.href).searchParams.get('map'));
  const first = state.maps.find((m) => m.id === wanted) || state.maps[0];
  select.value = String(first.id);
  try {
    await selectFloor(first.id);
    state.readyAt = performance.now();  // ms since navigation start (bench_review.mjs reads it)
    document.body.dataset.ready = 'yes';
  } catch (err) {
    showBanner(`Cannot load floor ${first.name}: ${err.message}`);
    document.body.dataset.ready = 'error';
  }
}

for (const button of document.querySelectorAll('#tabs button')) {
  button.addEventListener('click', () => {
    for (const b of document.querySelectorAll('#tabs button')) b.classList.toggle('active', b === button);
    for (const tab of document.querySelectorAll('.tab')) tab.hidden = tab.id !== `tab-${button.dataset.tab}`;
  });
}
for (const id of ['show-plan', 'show-nodes', 'show-adjacency', 'show-names']) $(id).addEventListener('change', draw);
$('zoom-in').addEventListener('click', () => { const r = canvas.getBoundingClientRect(); zoomAbout(r.width / 2, r.height / 2, 1.5); });
$('zoom-out').addEventListener('click', () => { const r = canvas.getBoundingClientRect(); zoomAbout(r.width / 2, r.height / 2, 1 / 1.5); });
$('zoom-fit').addEventListener('click', fitView);
window.addEventListener('resize', () => { resizeCanvas(); draw(); });

start();
