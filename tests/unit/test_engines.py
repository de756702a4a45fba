"""One convention for choosing the engines: SITL_<PATH>=python (or off), or SITL_ENGINES=python for all."""

from __future__ import annotations

import pytest

from sitl.core.engines import PATHS, wants_compiled


@pytest.fixture(autouse=True)
def clean_env(monkeypatch):
    for name in [f"SITL_{p}" for p in PATHS] + ["SITL_ENGINES"]:
        monkeypatch.delenv(name, raising=False)
    return monkeypatch


def test_compiled_unless_told(clean_env):
    assert all(wants_compiled(p) for p in PATHS)
    clean_env.setenv("SITL_KERNEL", "c")  # anything but python/off: compiled
    assert wants_compiled("KERNEL")


@pytest.mark.parametrize("value", ["python", "off", "Python ", "OFF"])
def test_one_path_or_all_forced_to_python(clean_env, value):
    clean_env.setenv("SITL_QUIET", value)
    assert not wants_compiled("QUIET") and wants_compiled("KERNEL")
    clean_env.delenv("SITL_QUIET")
    clean_env.setenv("SITL_ENGINES", value)
    assert not any(wants_compiled(p) for p in PATHS)


def test_an_unknown_path_is_an_error():
    with pytest.raises(ValueError, match="KERNAL"):
        wants_compiled("KERNAL")


def test_a_study_records_its_engines_and_refuses_mixed_workers():
    from sitl.runtime.engine_report import engine_report
    from sitl.study.dask_runner import MixedEngines, check_engines

    here = engine_report()
    assert set(here) == {"kernel", "control", "estimator", "quiet", "build", "python", "machine"}
    assert here["build"] == "none" or len(here["build"]) == 16
    assert check_engines({"tcp://a": here, "tcp://b": dict(here)}) == here
    other = dict(here, kernel="python" if here["kernel"] == "c" else "c")
    with pytest.raises(MixedEngines, match="tcp://b: .*kernel="):
        check_engines({"tcp://a": here, "tcp://b": other})
