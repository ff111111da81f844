"""The derivation is cached on disk and keyed by the deriving code."""

import subprocess
import sys

import numpy as np

from microscope_support.model import codegen
from microscope_support.model import derivation


def test_cache_is_written_once_and_reused(tmp_path, monkeypatch):
    monkeypatch.setenv("MICROSCOPE_SUPPORT_CACHE", str(tmp_path))
    codegen.generated_functions.cache_clear()
    try:
        first = codegen.generated_functions()
        files = list(tmp_path.glob("model_*.py"))
        assert len(files) == 1
        stamp = files[0].stat().st_mtime_ns
        codegen.generated_functions.cache_clear()
        second = codegen.generated_functions()
        assert files[0].stat().st_mtime_ns == stamp  # loaded, not re-derived
        args = [0.5] * len(derivation.PARAMETER_NAMES)
        np.testing.assert_array_equal(first["mass_matrix"](*args), second["mass_matrix"](*args))
        # Another reading of the spring frames is another cache entry.
        codegen.generated_functions((("A", "support_yaw"), ("B", "arm"), ("C", "arm"), ("O", "base")))
        assert len(list(tmp_path.glob("model_*.py"))) == 2
    finally:
        codegen.generated_functions.cache_clear()


def test_cached_source_equals_a_fresh_derivation(tmp_path):
    """The cached numeric functions agree with sympy's own evaluation of the derived M."""

    model = derivation.derive()
    rng = np.random.default_rng(3)
    values = rng.uniform(0.2, 1.5, len(derivation.PARAMETER_NAMES))
    subs = dict(zip(model["parameters"], values))
    exact = np.array(model["mass_matrix"].evalf(subs=subs), dtype=float)
    cached = codegen.generated_functions()["mass_matrix"](*values)
    np.testing.assert_allclose(cached, exact, rtol=1e-12)


def test_import_does_not_derive(tmp_path):
    """Importing the package (with a warm cache) does not import sympy."""
    code = (
        "import sys, microscope_support; from microscope_support import evaluate, load_design; "
        "evaluate(load_design(), 4); print('sympy' in sys.modules)"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"
