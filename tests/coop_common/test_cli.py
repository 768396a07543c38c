"""The shared CLI machinery: one BLAS thread unless the user chose, before numpy is loaded."""

from __future__ import annotations

import os
import subprocess
import sys

from coop_common.cli import single_threaded_blas


def test_blas_threads_default_to_one_and_a_user_setting_wins(monkeypatch):
    monkeypatch.delenv("OPENBLAS_NUM_THREADS", raising=False)
    single_threaded_blas()
    assert os.environ["OPENBLAS_NUM_THREADS"] == "1"
    monkeypatch.setenv("OPENBLAS_NUM_THREADS", "3")
    single_threaded_blas()
    assert os.environ["OPENBLAS_NUM_THREADS"] == "3"


def test_the_cli_sets_it_before_numpy_is_imported():
    code = ("import os, sys\nfrom aslb_coop.__main__ import main\n"
            "assert 'numpy' not in sys.modules\n"
            "try:\n    main(['robots', '--help'])\nexcept SystemExit:\n    pass\n"
            "print(os.environ['OPENBLAS_NUM_THREADS'])\n")
    env = {k: v for k, v in os.environ.items() if k != "OPENBLAS_NUM_THREADS"}
    proc = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True,
                          text=True, timeout=60)
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.splitlines()[-1] == "1"
