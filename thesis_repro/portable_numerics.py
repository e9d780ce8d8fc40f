"""The portable numerics mode: matrix products that round alike on every x86-64 CPU with AVX.

TF 1.15.5's wheel computes its matrix products with MKL-DNN's GEMM by default (its "custom
contraction kernel"), which picks its instructions when it runs: on a CPU with AVX-512 it
takes `jit_avx512_common_gemm_f32`, which sums in another order than the AVX2 kernel, and
the last bits of every product differ. TF reads `TENSORFLOW_USE_CUSTOM_CONTRACTION_KERNEL`
once, at the first contraction of a process; with `0` it uses Eigen's own contraction,
compiled into the wheel for AVX, which does not look at the CPU's instructions. Measured
on an AVX2 and an AVX-512 CPU (results/benchmarks/cross_cpu.md): in this mode the quick
runs of the given-state half are bit for bit equal on both, those of the pixel half are
not (some op of the latent models, not yet found, still rounds by the CPU); its units at
thesis settings take 0.96-1.15 times their native time (DEVIATIONS.md, "Portable
numerics").

Quick runs (`--quick`), and so the regression reference in results/quick/ and tier 1, run
in this mode; thesis-setting runs run in the default (native) mode unless the variable is
set, and every run record says which (`run.json`: `portable_numerics`).
"""
import os
import sys

VARIABLE = "TENSORFLOW_USE_CUSTOM_CONTRACTION_KERNEL"
OFF_VALUES = ("0", "false")  # what TF's ReadBoolFromEnvVar reads as false


def is_on(environ=None):
    """Whether this process's TF products use Eigen's contraction (the portable mode)."""
    return (os.environ if environ is None else environ).get(VARIABLE, "").lower() in OFF_VALUES


def switch_on():
    """Put this process, and every process it starts, in the portable mode.

    Raises:
      RuntimeError: TensorFlow is loaded already in the native mode, so its first
        contraction may have fixed the kernel (TF reads the variable once).
    """
    if is_on():
        return
    if "tensorflow" in sys.modules:
        raise RuntimeError("the portable numerics mode must be chosen before TensorFlow is "
                           "imported: set %s=0 in the environment of this process" % VARIABLE)
    os.environ[VARIABLE] = "0"


def environment(portable, environ=None):
    """A copy of `environ` (default `os.environ`) for a child process of the portable mode
    (the variable set to 0) or of the native one (the variable removed)."""
    env = dict(os.environ if environ is None else environ)
    env.pop(VARIABLE, None)
    if portable:
        env[VARIABLE] = "0"
    return env
