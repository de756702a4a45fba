"""The parity comparison on observations made by hand (no vehicles): verdicts, tolerances, kept reasons."""

from __future__ import annotations

from sitl.parity.compare import DIFFERENT, IDENTICAL, ONLY_OURS, ONLY_REFERENCE, compare, summary
from sitl.parity.kept import CLIENT_READS
from sitl.parity.report import markdown


def _by_key(findings):
    return {(f.category, f.key): f for f in findings}


def test_verdicts_and_stream_rates_within_a_quarter_are_one_rate():
    ours = {"streams": {"group.EXTRA1.ATTITUDE": 4.0, "group.EXTRA1.AHRS2": 4.0, "request.SYSTEM_TIME":
                        {"result": 0, "arrived": True}},
            "identity": {"HEARTBEAT.type": 2, "mode.4": "GUIDED"}}
    ref = {"streams": {"group.EXTRA1.ATTITUDE": 3.4, "group.EXTRA1.AHRS2": 2.0, "group.EXTRA1.PID_TUNING": 4.0,
                       "request.SYSTEM_TIME": {"result": 0, "arrived": False}},
           "identity": {"HEARTBEAT.type": 2, "mode.4": "GUIDED", "mode.27": "AUTO RTL"}}
    f = _by_key(compare(ours, ref))
    assert f[("streams", "group.EXTRA1.ATTITUDE")].verdict == IDENTICAL      # 3.4 vs 4.0: within 25 %
    assert f[("streams", "group.EXTRA1.AHRS2")].verdict == DIFFERENT         # 2 vs 4
    assert f[("streams", "group.EXTRA1.PID_TUNING")].verdict == ONLY_REFERENCE
    assert f[("streams", "request.SYSTEM_TIME")].verdict == DIFFERENT
    assert f[("identity", "mode.27")].verdict == ONLY_REFERENCE and "not offered" in f[("identity", "mode.27")].reason
    assert f[("identity", "HEARTBEAT.type")].verdict == IDENTICAL and not f[("identity", "HEARTBEAT.type")].unexplained


def test_parameters_compare_type_and_default_and_the_kept_rules_apply():
    p = lambda t, v, d=None: {"type": t, "value": v, "default": v if d is None else d}  # noqa: E731
    ours = {"params": {"ANGLE_MAX": p("INT16", 3000), "ATC_ANG_RLL_P": p("REAL32", 4.5),
                       "SIM_SHOVE_TIME": p("REAL32", 0), "LNCH_VEL": p("REAL32", 60), "FENCE_RADIUS": p("REAL32", 300)}}
    ref = {"params": {"ANGLE_MAX": p("INT16", 3000), "ATC_ANG_RLL_P": p("REAL32", 4.5),
                      "SIM_SHOVE_TIME": p("INT32", 0), "FENCE_RADIUS": p("REAL32", 150, 300),
                      "EK3_ENABLE": p("INT8", 1), "SYSID_THISMAV": p("INT16", 1)}}
    f = _by_key(compare(ours, ref))
    assert f[("params", "ANGLE_MAX")].verdict == IDENTICAL
    # A default the defaults file changed is still the same default.
    assert f[("params", "FENCE_RADIUS")].verdict == IDENTICAL
    shove = f[("params", "SIM_SHOVE_TIME")]
    assert shove.verdict == DIFFERENT and "type REAL32 against INT32" in shove.how and shove.unexplained
    assert f[("params", "LNCH_VEL")].verdict == ONLY_OURS and not f[("params", "LNCH_VEL")].unexplained
    # A feature we do not model is absent, kept; one a client reads is not covered by that.
    assert not f[("params", "EK3_ENABLE")].unexplained
    assert "SYSID_THISMAV" in CLIENT_READS and f[("params", "SYSID_THISMAV")].unexplained
    s = summary(compare(ours, ref))["params"]
    assert (s[IDENTICAL], s[DIFFERENT], s[ONLY_OURS], s[ONLY_REFERENCE]) == (3, 1, 1, 2)
    assert s["unexplained"] == 2 and s["kept"] == 2
    text = markdown(compare(ours, ref), {"params": {"ours": 5, "reference": 6, "matched": 3}})
    assert "**unexplained**" in text and "`SYSID_THISMAV`" in text and "EK3_ENABLE" not in text
