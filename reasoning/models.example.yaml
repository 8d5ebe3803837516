# Models file for `reasonnavi reason --models models.yaml --model NAME`. Each entry names a model
# and overrides the defaults of its `spec` (provider/model, resolved with the SDK environment
# variables). Unknown keys are rejected. Keys come from api_key_env or api_key_file (mode 0600).
models:
  gpt5:
    spec: openai/gpt-5
    send_temperature: false          # reasoning models reject temperature 0
    token_limit_field: max_completion_tokens
    max_output_tokens: 8000          # reasoning tokens count against it
    reasoning_effort: low
    requests_per_minute: 60
    retries: 4                       # attempts = retries + 1 (default 2 retries)
  local-qwen:
    spec: openai/Qwen2.5-VL-7B-Instruct
    base_url: http://127.0.0.1:8000/v1   # vLLM / llama.cpp / SGLang / LM Studio
    token_limit_field: max_tokens        # self-hosted servers map only max_tokens
    api_key_env: VLLM_API_KEY            # unset: no Authorization header
    timeout_s: 300                     # per attempt; default 120 s, 0.1..1800 s
    max_response_bytes: 1048576          # default 8 MiB; larger replies are refused
  gemini-pro:
    spec: gemini/gemini-2.5-pro
    thinking_budget: 1024
    max_output_tokens: 8192
  claude:
    spec: anthropic/claude-sonnet-4-5
    api_key_file: ~/.config/reasonnavi/anthropic.key
    max_output_tokens: 4096
  qwen-ollama:
    spec: ollama/qwen2.5vl
    num_ctx: 16384                   # Ollama's 4096-token default overflows with a 1024 px image
