"""Rig controller code: the control laws as dependency-free C, from the engine's law source.

* :mod:`.interface` — the C structs (gains, model, memory, input, output), initial memory;
* :mod:`.law` — a controller's sample step as CasADi SX and as C statements;
* :mod:`.source` — the law source of a controller and its hash;
* :mod:`.generate` — CasADi SX of the per-sample dispatch → C99 (``ehfls-tune codegen``);
* :mod:`.verify` — the stamp of generated code against a gain file (``check --code``).
"""

from .generate import GeneratedCode, generate_code, write_code
from .law import CodegenError, step_function
from .source import law_hash

__all__ = ["CodegenError", "GeneratedCode", "generate_code", "law_hash", "step_function", "write_code"]
