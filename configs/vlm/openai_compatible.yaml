# Any OpenAI-compatible endpoint (vLLM, SGLang, a hosted API). Set the endpoint through the environment
# or on the command line, e.g.
#   ARS_VLM_BASE_URL=http://gpu01:8000/v1 ARS_VLM_MODEL=my-model python -m ars.preflight vlm=openai_compatible
# Defaults are the safe ones: no thinking switch sent, images of tool results in a separate user message.
name: openai_compatible
base_url: ${oc.env:ARS_VLM_BASE_URL,http://localhost:8000/v1}
model: ${oc.env:ARS_VLM_MODEL,???}  # '???' = not set: export ARS_VLM_MODEL or pass vlm.model=...
api_key_env: ARS_VLM_API_KEY
timeout_s: 600
max_retries: 4
backoff_s: 2.0
max_backoff_s: 60.0
max_retry_after_s: 120.0           # cap on a 429/503 Retry-After the client honours
breaker_failures: 5                # requests failing every retry in a row before the run drops this endpoint (0: never)
temperature: null                  # null = the server's default
top_p: null
max_tokens: 8192
seed: null
thinking: null                     # null = do not send chat_template_kwargs
thinking_kwarg: enable_thinking
extra_body: {}
media_in_tool_messages: false
image_format: png
jpeg_quality: 90
token_family: qwen3-vl             # only affects offline estimates; qwen2.5-vl for Qwen2.5-VL servers
min_pixels: null
max_pixels: null
token_budget: null
concurrency: 8
