# Qwen3.6-27B served by vLLM on this machine (the paper's main model). Start the server with the
# `vllm serve` line in ars/preflight.py's docstring, then check it: python -m ars.preflight vlm=qwen36_27b_vllm
name: qwen36_27b_vllm
base_url: http://localhost:8000/v1
model: Qwen/Qwen3.6-27B            # must equal the server's --served-model-name (default: the HF id)
api_key_env: ARS_VLM_API_KEY       # name of the env var; unset -> the placeholder key "EMPTY"
timeout_s: 600                     # per attempt; long thinking turns with many images take minutes
max_retries: 4
backoff_s: 2.0
max_backoff_s: 60.0
max_retry_after_s: 120.0           # cap on a 429/503 Retry-After the client honours
breaker_failures: 5                # requests failing every retry in a row before the run drops this endpoint (0: never)
temperature: 1.0                   # Qwen thinking-mode sampling (model card recommendation, check yours)
top_p: 0.95
max_tokens: 16384                  # completion budget per query, reasoning included
seed: null
thinking: true                     # sent as chat_template_kwargs.enable_thinking
thinking_kwarg: enable_thinking
extra_body:
  top_k: 20                        # vLLM sampling extension, not part of the OpenAI API
media_in_tool_messages: true       # vLLM renders image parts inside tool messages for Qwen templates
image_format: png
jpeg_quality: 90
token_family: qwen3-vl             # 16 px patches merged 2x2 (factor 32)
min_pixels: null                   # null = the family default; must match the server's processor
max_pixels: null
token_budget: null                 # prompt + completion tokens per run; null = unlimited
concurrency: 32                    # requests in flight; keep <= the server's --max-num-seqs
