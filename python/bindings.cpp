// The `reasonnavi` Python module: the module itself and the core vocabulary (points, poses,
// grids, camera, detections, observations, actions). Depth and grids are exposed as numpy views
// of the C++ vectors (no copy, the view keeps its owner alive); a numpy array passed in is copied
// once into the C++ vector that DepthImage or OccupancyGrid owns (docs/design.md §3.9).
#include "bindings.hpp"

#include <pybind11/numpy.h>
#include <pybind11/operators.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <cstring>
#include <string>
#include <vector>

#include "reasonnavi/core/agent.hpp"
#include "reasonnavi/core/grid.hpp"
#include "reasonnavi/sim/world.hpp"

namespace py = pybind11;

namespace reasonnavi::python {
namespace {

using FloatArray = py::array_t<float, py::array::c_style | py::array::forcecast>;
using ByteArray = py::array_t<std::uint8_t, py::array::c_style | py::array::forcecast>;

Error BadValue(const std::string& field, const std::string& what) {
  return MakeError(ErrorCode::kInvalidArgument, field, ": ", what);
}

// Read-only: the C++ side is immutable from Python (and Navigator.step reads it without the GIL).
py::array ReadOnly(py::array array) {
  array.attr("setflags")(py::arg("write") = false);
  return array;
}

// A 2-D read-only numpy view of `count_rows` x `count_cols` elements at `data`, owned by `owner`.
template <typename T>
py::array View2(const T* data, int count_rows, int count_cols, const py::object& owner) {
  const auto cols = static_cast<py::ssize_t>(count_cols);
  const auto item = static_cast<py::ssize_t>(sizeof(T));
  return ReadOnly(
      py::array_t<T>(std::vector<py::ssize_t>{static_cast<py::ssize_t>(count_rows), cols},
                     std::vector<py::ssize_t>{cols * item, item}, data, owner));
}

OccupancyGrid GridFromArray(const ByteArray& cells, double resolution_m, Point2 origin) {
  if (cells.ndim() != 2) Raise(BadValue("cells", "must be a 2-D array (rows x cols)"));
  OccupancyGrid grid;
  grid.frame = {.rows = static_cast<int>(cells.shape(0)),
                .cols = static_cast<int>(cells.shape(1)),
                .resolution_m = resolution_m,
                .origin = origin};
  grid.cells.resize(grid.frame.size());
  const std::uint8_t* in = cells.data();
  for (std::size_t i = 0; i < grid.cells.size(); ++i) {
    if (in[i] > 2) {
      Raise(BadValue("cells", "value " + std::to_string(in[i]) + " at index " + std::to_string(i) +
                                  " (0 free, 1 occupied, 2 unknown)"));
    }
    grid.cells[i] = static_cast<CellState>(in[i]);
  }
  Check(Validate(grid));
  return grid;
}

// A detection from a Detection object or a dict {category, box: (x0, y0, x1, y1), score, mask}.
Detection ToDetection(const py::handle& item) {
  if (py::isinstance<Detection>(item)) return item.cast<Detection>();
  if (!py::isinstance<py::dict>(item)) {
    Raise(BadValue("detections", "each must be a reasonnavi.Detection or a dict"));
  }
  const auto d = item.cast<py::dict>();
  for (const auto& kv : d) {
    const auto key = kv.first.cast<std::string>();
    if (key != "category" && key != "box" && key != "score" && key != "mask") {
      Raise(BadValue("detections", "unknown key '" + key + "' (category, box, score, mask)"));
    }
  }
  if (!d.contains("category") || !d.contains("box")) {
    Raise(BadValue("detections", "a dict needs 'category' and 'box'"));
  }
  Detection det;
  det.category = d["category"].cast<std::string>();
  const auto box = d["box"].cast<std::vector<int>>();
  if (box.size() != 4) Raise(BadValue("detections.box", "must be (x0, y0, x1, y1)"));
  det.x0 = box[0];
  det.y0 = box[1];
  det.x1 = box[2];
  det.y1 = box[3];
  det.score = d.contains("score") ? d["score"].cast<float>() : 1.0f;
  if (d.contains("mask") && !d["mask"].is_none()) {
    const auto mask = d["mask"].cast<ByteArray>();
    det.mask.assign(mask.data(), mask.data() + mask.size());
  }
  return det;
}

// Box inside the image, x0 <= x1, y0 <= y1, mask empty or box-sized.
void CheckDetection(const Detection& d, int width, int height) {
  if (d.x0 < 0 || d.y0 < 0 || d.x1 > width || d.y1 > height || d.x0 > d.x1 || d.y0 > d.y1) {
    Raise(BadValue("detections.box", "(" + std::to_string(d.x0) + ", " + std::to_string(d.y0) +
                                         ", " + std::to_string(d.x1) + ", " + std::to_string(d.y1) +
                                         ") is not inside the " + std::to_string(width) + "x" +
                                         std::to_string(height) + " image"));
  }
  const auto area = static_cast<std::size_t>(d.x1 - d.x0) * static_cast<std::size_t>(d.y1 - d.y0);
  if (!d.mask.empty() && d.mask.size() != area) {
    Raise(BadValue("detections.mask", "has " + std::to_string(d.mask.size()) +
                                          " values, the box needs " + std::to_string(area)));
  }
}

// The one copy of the Python path: the numpy depth into DepthImage's vector.
Observation MakeObservation(const Pose2& pose, const FloatArray& depth,
                            const CameraIntrinsics& intrinsics, const py::list& detections,
                            int step, bool last_action_collided) {
  if (depth.ndim() != 2) Raise(BadValue("depth", "must be a 2-D array (height x width) [m]"));
  Observation obs{.step = step, .pose = pose, .intrinsics = intrinsics};
  obs.depth.height = static_cast<int>(depth.shape(0));
  obs.depth.width = static_cast<int>(depth.shape(1));
  if (obs.depth.width != intrinsics.width || obs.depth.height != intrinsics.height) {
    Raise(BadValue("depth", "is " + std::to_string(obs.depth.width) + "x" +
                                std::to_string(obs.depth.height) + " but the intrinsics say " +
                                std::to_string(intrinsics.width) + "x" +
                                std::to_string(intrinsics.height)));
  }
  obs.depth.depth_m.resize(static_cast<std::size_t>(depth.size()));
  std::memcpy(obs.depth.depth_m.data(), depth.data(), obs.depth.depth_m.size() * sizeof(float));
  for (const auto& item : detections) {
    obs.detections.push_back(ToDetection(item));
    CheckDetection(obs.detections.back(), obs.depth.width, obs.depth.height);
  }
  obs.last_action_collided = last_action_collided;
  return obs;
}

void RegisterGeometry(py::module_& m) {
  py::class_<Point2>(m, "Point2", "A world point [m] (x east, y north).")
      .def(py::init([](double x, double y) { return Point2{.x = x, .y = y}; }), py::arg("x"),
           py::arg("y"))
      .def_readwrite("x", &Point2::x)
      .def_readwrite("y", &Point2::y)
      .def(py::self == py::self)
      .def("__iter__", [](const Point2& p) { return py::iter(py::make_tuple(p.x, p.y)); })
      .def("__repr__", [](const Point2& p) {
        return "Point2(" + py::repr(py::float_(p.x)).cast<std::string>() + ", " +
               py::repr(py::float_(p.y)).cast<std::string>() + ")";
      });
  py::class_<Pose2>(m, "Pose2", "A world pose: x, y [m], yaw [rad] CCW from +x.")
      .def(py::init(
               [](double x, double y, double yaw) { return Pose2{.x = x, .y = y, .yaw = yaw}; }),
           py::arg("x"), py::arg("y"), py::arg("yaw") = 0.0)
      .def_readwrite("x", &Pose2::x)
      .def_readwrite("y", &Pose2::y)
      .def_readwrite("yaw", &Pose2::yaw)
      .def(py::self == py::self)
      .def("__iter__", [](const Pose2& p) { return py::iter(py::make_tuple(p.x, p.y, p.yaw)); })
      .def("__repr__", [](const Pose2& p) {
        return "Pose2(" + std::to_string(p.x) + ", " + std::to_string(p.y) + ", " +
               std::to_string(p.yaw) + ")";
      });
}

void RegisterGrid(py::module_& m) {
  py::class_<OccupancyGrid>(m, "OccupancyGrid",
                            "A static map: cells 0 free, 1 occupied, 2 unknown; row 0 at the top "
                            "(ROS map_server frame, docs/design.md §4.2).")
      .def_static("from_array", &GridFromArray, py::arg("cells"), py::arg("resolution_m"),
                  py::arg("origin") = Point2{},
                  "Copies a rows x cols uint8 array. Raises InvalidArgumentError naming the "
                  "field (cells, rows, cols, resolution_m).")
      .def_property_readonly("rows", [](const OccupancyGrid& g) { return g.frame.rows; })
      .def_property_readonly("cols", [](const OccupancyGrid& g) { return g.frame.cols; })
      .def_property_readonly("resolution_m",
                             [](const OccupancyGrid& g) { return g.frame.resolution_m; })
      .def_property_readonly("origin", [](const OccupancyGrid& g) { return g.frame.origin; })
      .def_property_readonly(
          "cells",
          [](const py::object& self) {
            const auto& g = self.cast<const OccupancyGrid&>();
            static_assert(sizeof(CellState) == 1);
            return View2(reinterpret_cast<const std::uint8_t*>(g.cells.data()), g.frame.rows,
                         g.frame.cols, self);
          },
          "rows x cols uint8 view of the cells (no copy).")
      .def("cell_center", [](const OccupancyGrid& g, int row, int col) {
        return g.frame.CellCenter({.row = row, .col = col});
      });
}

void RegisterCamera(py::module_& m) {
  py::class_<CameraIntrinsics>(m, "CameraIntrinsics", "A pinhole depth camera on the agent.")
      .def(py::init<>())
      .def_static(
          "from_hfov",
          [](int width, int height, double hfov_deg, double mount_height_m, double min_depth_m,
             double max_depth_m) {
            const sim::CameraConfig c{.width = width,
                                      .height = height,
                                      .hfov_deg = hfov_deg,
                                      .height_m = mount_height_m,
                                      .min_depth_m = min_depth_m,
                                      .max_depth_m = max_depth_m};
            Check(sim::Validate(c));
            return sim::MakeIntrinsics(c);
          },
          py::arg("width") = 640, py::arg("height") = 480, py::arg("hfov_deg") = 79.0,
          py::arg("mount_height_m") = 0.88, py::arg("min_depth_m") = 0.5,
          py::arg("max_depth_m") = 5.0,
          "Square pixels, principal point at the centre. Raises InvalidArgumentError.")
      .def_readwrite("width", &CameraIntrinsics::width)
      .def_readwrite("height", &CameraIntrinsics::height)
      .def_readwrite("fx", &CameraIntrinsics::fx)
      .def_readwrite("fy", &CameraIntrinsics::fy)
      .def_readwrite("cx", &CameraIntrinsics::cx)
      .def_readwrite("cy", &CameraIntrinsics::cy)
      .def_readwrite("mount_height_m", &CameraIntrinsics::mount_height_m)
      .def_readwrite("min_depth_m", &CameraIntrinsics::min_depth_m)
      .def_readwrite("max_depth_m", &CameraIntrinsics::max_depth_m);
  py::class_<Detection>(m, "Detection", "A detected object in the depth image's pixel frame.")
      .def(py::init([](const std::string& category, const std::vector<int>& box, float score,
                       const py::object& mask) {
             py::dict d;
             d["category"] = category;
             d["box"] = box;
             d["score"] = score;
             d["mask"] = mask;
             return ToDetection(d);
           }),
           py::arg("category"), py::arg("box"), py::arg("score") = 1.0f,
           py::arg("mask") = py::none())
      .def_readwrite("category", &Detection::category)
      .def_property_readonly(
          "box", [](const Detection& d) { return py::make_tuple(d.x0, d.y0, d.x1, d.y1); })
      .def_readwrite("score", &Detection::score)
      .def_property_readonly("mask", [](const py::object& self) -> py::object {
        const auto& d = self.cast<const Detection&>();
        if (d.mask.empty()) return py::none();
        return View2(d.mask.data(), d.y1 - d.y0, d.x1 - d.x0, self);
      });
}

void RegisterObservation(py::module_& m) {
  py::class_<Observation>(m, "Observation",
                          "What the agent senses at one step. Built from numpy, the depth is "
                          "copied once into C++; from World.observe() it is never copied.")
      .def(py::init(&MakeObservation), py::arg("pose"), py::arg("depth"), py::arg("intrinsics"),
           py::arg("detections") = py::list(), py::arg("step") = 0,
           py::arg("last_action_collided") = false)
      .def_readonly("step", &Observation::step)
      .def_readonly("pose", &Observation::pose)
      .def_readonly("intrinsics", &Observation::intrinsics)
      .def_readonly("detections", &Observation::detections)
      .def_readonly("last_action_collided", &Observation::last_action_collided)
      .def_property_readonly(
          "depth",
          [](const py::object& self) {
            const auto& o = self.cast<const Observation&>();
            return View2(o.depth.depth_m.data(), o.depth.height, o.depth.width, self);
          },
          "height x width float32 view [m] (no copy).")
      .def_property_readonly("rgb", [](const py::object& self) -> py::object {
        const auto& o = self.cast<const Observation&>();
        if (o.rgb.width == 0) return py::none();
        const auto w = static_cast<py::ssize_t>(o.rgb.width);
        const auto c = static_cast<py::ssize_t>(o.rgb.channels);
        return ReadOnly(py::array_t<std::uint8_t>(
            std::vector<py::ssize_t>{static_cast<py::ssize_t>(o.rgb.height), w, c},
            std::vector<py::ssize_t>{w * c, c, py::ssize_t{1}}, o.rgb.pixels.data(), self));
      });
}

}  // namespace

void RegisterCore(py::module_& m) {
  py::enum_<Action>(m, "Action", "The Habitat ObjectNav action space.")
      .value("STOP", Action::kStop)
      .value("MOVE_FORWARD", Action::kMoveForward)
      .value("TURN_LEFT", Action::kTurnLeft)
      .value("TURN_RIGHT", Action::kTurnRight);
  RegisterGeometry(m);
  RegisterGrid(m);
  RegisterCamera(m);
  RegisterObservation(m);
}

}  // namespace reasonnavi::python

PYBIND11_MODULE(reasonnavi, m) {
  m.doc() =
      "reasonnavi: cached global reasoning on site bundles, the online executor and the "
      "evaluation world, from Python. Errors raise reasonnavi.Error subclasses.";
  reasonnavi::python::RegisterErrors(m);
  reasonnavi::python::RegisterCore(m);
  reasonnavi::python::RegisterSim(m);
  reasonnavi::python::RegisterDeploy(m);
}
