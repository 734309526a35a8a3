"""The portability matrix only names math kernels the CPU can run."""
from __future__ import annotations

from pathlib import Path

from pptutor.book.portable import ci_configuration, cpu_flags, portability_matrix, supported_cores

CPUINFO = "processor\t: 0\nflags\t\t: fpu sse2 pni ssse3 sse4_1 sse4_2 avx\nbogomips: 1\n"


def test_cores_follow_the_flags():
    assert cpu_flags(CPUINFO) == {"fpu", "sse2", "pni", "ssse3", "sse4_1", "sse4_2", "avx"}
    assert supported_cores(cpu_flags(CPUINFO)) == ["Prescott", "Nehalem", "Sandybridge"]
    assert supported_cores({"pni", "sse4_2", "avx", "avx2", "fma"}) == ["Prescott", "Nehalem", "Sandybridge",
                                                                        "Haswell"]
    assert supported_cores({"avx512f", "avx2", "fma"}) == []        # no SSE3 flag: nothing is assumed
    # AVX-512 needs all five subsets, and every older core's flags
    five = {"avx512f", "avx512cd", "avx512bw", "avx512dq", "avx512vl"}
    assert "SkylakeX" in supported_cores({"pni", "sse4_2", "avx", "avx2", "fma", *five})
    assert "SkylakeX" not in supported_cores({"pni", "sse4_2", "avx", "avx2", "fma", *(five - {"avx512vl"})})


def test_matrix_has_defaults_every_core_and_a_narrowed_numpy_torch():
    flags = {"pni", "sse4_2", "avx", "avx2", "fma"}
    matrix = dict(portability_matrix(flags))
    assert matrix["default"] == {}
    assert [k for k in matrix if k.startswith("openblas=")] == [f"openblas={c}" for c in supported_cores(flags)]
    narrow = matrix["numpy+torch baseline"]
    assert narrow["ATEN_CPU_CAPABILITY"] == "default" and narrow["OPENBLAS_CORETYPE"] == "Prescott"
    ci = ci_configuration(flags)
    assert ci["OPENBLAS_CORETYPE"] == "Sandybridge" and ci["ATEN_CPU_CAPABILITY"] == "default"


def test_this_machine_supports_a_matrix():
    assert len(supported_cores(cpu_flags())) >= 3


def test_the_nbval_sanitizer_masks_no_result_digits():
    """Only addresses, ports and progress bars are masked: a number with a unit (a time, a length) or a
    bare rate passes through every replacement unchanged, so nbval compares its digits."""
    import configparser
    import re

    cfg = configparser.ConfigParser()
    cfg.read(Path(__file__).with_name("nbval_sanitize.cfg"))
    results = ["median 0.40 s CPU", "duration 3.99 s", "0.07 ms", "2.914 +- 0.010", "0.94 [0.91, 0.96], n=300",
               "tilt < 1 deg", "7 s to a mean of 2.9", "1e-12"]
    for section in cfg.sections():
        rx = re.compile(cfg[section]["regex"])
        for text in results:
            assert rx.sub(cfg[section]["replace"], text) == text, (section, text)
    assert re.compile(cfg["memory addresses"]["regex"]).search("<object at 0x7f3a2c1b9e50>")
