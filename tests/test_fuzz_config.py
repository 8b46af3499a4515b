"""Property-based test of bad study configurations (hypothesis): 200 random bad values put into
the default config are each refused by the workflow's validation (workflow/configcheck.py, the
same function the Snakefile calls before any job) with a message that names the key."""
import copy
import math
import sys
from pathlib import Path

import pytest
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO / "workflow"))
import configcheck  # noqa: E402
from snakemake.exceptions import WorkflowError  # noqa: E402

from rhodsph.options import CFL_MAX  # noqa: E402

BASE = yaml.safe_load((REPO / "config" / "config.yaml").read_text())

junk = st.one_of(st.none(), st.text(max_size=5), st.lists(st.integers(), max_size=2), st.booleans())
not_positive = st.one_of(st.floats(max_value=0.0, allow_nan=False), st.integers(max_value=0), junk)
not_positive_int = st.one_of(st.integers(max_value=0), st.floats(allow_nan=False).filter(lambda f: f != int(f) if math.isfinite(f) else True), junk)
bad_resolutions = st.one_of(st.just([]), st.lists(st.integers(max_value=4), min_size=1, max_size=2),
                            st.just([20, 20]), st.lists(st.floats(allow_nan=False).filter(lambda f: not f.is_integer() if math.isfinite(f) else True), min_size=1, max_size=2),
                            st.none(), st.text(max_size=3))
not_a_scheme = st.one_of(st.text(max_size=8).filter(lambda s: s not in ("rhod", "delta-plus", "plain")), st.integers(), st.none())

# (key path, strategy of bad values); the message must name the path
BAD = [
    (("results",), st.one_of(st.just(""), st.integers(), st.none(), st.lists(st.text(), max_size=1))),
    (("threads",), not_positive_int),
    (("wall_limit_minutes",), st.one_of(st.integers(max_value=29), st.text(max_size=3), st.none())),
    (("checkpoint_minutes",), not_positive),
    (("cases", "coalescence", "Re"), not_positive),
    (("cases", "coalescence", "We"), not_positive),
    (("cases", "coalescence", "N"), bad_resolutions),
    (("cases", "coalescence", "t_end"), not_positive),
    (("cases", "coalescence", "snapshots"), not_positive_int),
    (("cases", "coalescence", "variants"), st.one_of(st.just([]), st.lists(st.text(min_size=1, max_size=6).filter(lambda s: s not in BASE["variants"]), min_size=1, max_size=2))),
    (("cases", "oscillating-drop", "a"), not_positive),
    (("cases", "oscillating-drop", "mode"), st.one_of(st.integers(max_value=1), junk)),
    (("variants", "rhod", "scheme"), not_a_scheme),
    (("variants", "rhod", "c0"), not_positive),
    (("variants", "rhod", "cfl"), st.one_of(not_positive, st.floats(min_value=CFL_MAX, exclude_min=True, allow_infinity=False))),
    (("stability", "case"), st.text(max_size=6).filter(lambda s: s not in BASE["cases"])),
    (("stability", "N"), bad_resolutions),
    (("stability", "schemes"), st.lists(not_a_scheme, min_size=1, max_size=2)),
    (("energy", "n_t"), st.one_of(st.integers(max_value=1), junk)),
    (("figures", "fig2", "N"), st.integers(min_value=41, max_value=10_000)),
    (("figures", "fig4", "case"), st.text(max_size=6).filter(lambda s: s not in BASE["cases"])),
]
UNKNOWN = st.tuples(st.sampled_from([(), ("cases", "coalescence"), ("variants", "rhod"), ("stability",)]),
                    st.text(alphabet="abcdefghij_", min_size=1, max_size=8))


def key_text(path):
    return "config" + "".join(f".{p}" for p in path)


@settings(max_examples=200, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.one_of([st.tuples(st.just(p), s) for p, s in BAD]))
def test_every_bad_config_value_is_refused_naming_its_key(case):
    path, value = case
    cfg = copy.deepcopy(BASE)
    node = cfg
    for p in path[:-1]:
        node = node[p]
    node[path[-1]] = value
    with pytest.raises(WorkflowError) as exc:
        configcheck.validate_config(cfg)
    msg = str(exc.value)
    assert msg.startswith("invalid configuration:"), msg
    assert key_text(path) in msg, (path, value, msg)


@settings(max_examples=200, deadline=None)
@given(UNKNOWN)
def test_unknown_config_keys_are_refused_naming_them(case):
    where, name = case
    cfg = copy.deepcopy(BASE)
    node = cfg
    for p in where:
        node = node[p]
    if name in node:
        return
    node[name] = 1
    with pytest.raises(WorkflowError) as exc:
        configcheck.validate_config(cfg)
    msg = str(exc.value)
    # "unknown key config.x.y", or for a known parameter of another scene "config.x.y: not a parameter"
    assert f"unknown key {key_text(where + (name,))}" in msg or f"{key_text(where + (name,))}: not a parameter" in msg, msg


def test_the_default_configs_pass():
    configcheck.validate_config(copy.deepcopy(BASE))


def test_a_variant_resolution_outside_the_case_list_is_refused():
    """An overlay config that replaces a case's N but not its variant_N is told so by name."""
    cfg = copy.deepcopy(BASE)
    cfg["cases"]["coalescence"]["variant_N"] = {"delta-plus": [20, 80]}
    with pytest.raises(WorkflowError) as exc:
        configcheck.validate_config(cfg)
    assert "config.cases.coalescence.variant_N.delta-plus: 80 not among config.cases.coalescence.N" in str(exc.value)
    cfg["cases"]["coalescence"]["variant_N"] = {"delta-plus": [20]}
    configcheck.validate_config(cfg)
