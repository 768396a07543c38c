"""The test suite (mirrors the packages). One BLAS thread per process, as the CLIs use: under
``pytest -n auto`` every worker is a process, and a second OpenBLAS thread each only contends
for the same cores (set before numpy is first imported, in tests.conftest)."""

import os

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
