"""kinova_splat.config: strict dict round trip, --set overrides, JSON/TOML files."""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import pytest

from kinova_splat.cbf.registry import BarrierSpec
from kinova_splat.config import (
    apply_overrides,
    from_dict,
    load_config,
    merge,
    read_config_file,
    set_value,
    to_dict,
)
from kinova_splat.errors import ConfigError, KinovaSplatError
from kinova_splat.experiments.compare import AblationConfig, CompareConfig
from kinova_splat.experiments.shelf import ShelfConfig, quick_config


# A spec list of the same shape as the lead's cbf.registry.BarrierSpec (not on this branch).
@dataclass
class Spec:
    name: str
    params: dict[str, Any] = field(default_factory=dict)


@dataclass
class Inner:
    gain: float = 1.0
    steps: int = 3
    size: tuple[int, int] | None = (4, 3)
    lookahead: tuple[float, ...] = (0.1, 0.2)


@dataclass
class Outer:
    label: str = "x"
    inner: Inner = field(default_factory=Inner)
    point: tuple = (0.5, -0.5, 1.0)
    tags: list[str] = field(default_factory=lambda: ["a", "b"])
    threads: int | None = 1
    barriers: dict[str, list[Spec]] = field(
        default_factory=lambda: {
            "safety_only": [Spec("joint_limits")],
            "splat_cbf": [Spec("joint_limits"), Spec("perception", {"info_ratio": 0.8})],
        }
    )
    layers: list[Inner] = field(default_factory=lambda: [Inner(), Inner(gain=2.0)])
    extra: dict[str, Any] = field(default_factory=lambda: {"k": [1, 2], "n": None})
    flag: bool = False


@dataclass
class Checked:
    ratio: float = 0.5

    def __post_init__(self):
        if not 0 <= self.ratio < 1:
            raise ValueError(f"ratio must lie in [0, 1), got {self.ratio}")


def _json(d):
    return json.loads(json.dumps(d))


# ---------------------------------------------------------------------------- round trip
def test_shelf_config_round_trips_through_json():
    cfg = quick_config()
    cfg.filter.task_frame = "camera_color_frame"
    cfg.barriers["splat_cbf"][-1].params["threads"] = None
    d = _json(to_dict(cfg))
    back = from_dict(ShelfConfig, d)
    assert to_dict(back) == d
    assert back.mapper.fisher_resolution == (40, 30) and back.region_lower == cfg.region_lower
    perception = back.barriers["splat_cbf"][-1]
    assert isinstance(perception, BarrierSpec) and perception.name == "perception"
    assert perception.params == {"mask_band": 0.05, "threads": None}
    assert [s.name for s in back.barriers["safety_only"]] == [
        s.name for s in cfg.barriers["safety_only"]
    ]
    assert Path(back.scene).resolve() == Path(cfg.scene).resolve()
    assert back.scene == "scenes/shelf.xml"  # written relative to the working directory
    assert back.filter == cfg.filter and back.mapper == cfg.mapper


def test_nested_generic_round_trip():
    cfg = Outer(threads=None, extra={"deep": {"a": [1, {"b": 2}]}})
    d = _json(to_dict(cfg))
    assert d["barriers"]["splat_cbf"][1] == {"name": "perception", "params": {"info_ratio": 0.8}}
    back = from_dict(Outer, d)
    assert back == cfg
    assert isinstance(back.barriers["splat_cbf"][1], Spec) and isinstance(back.layers[1], Inner)
    assert back.inner.size == (4, 3) and back.point == (0.5, -0.5, 1.0)


def test_compare_config_round_trip_and_defaults():
    cc = CompareConfig(selectors=["random"], seeds=[3], protocol=quick_config())
    back = from_dict(CompareConfig, _json(to_dict(cc)))
    assert back.selectors == ["random"] and back.seeds == [3] and back.protocol.width == 80
    assert from_dict(CompareConfig, {}).controllers == ["safety_only", "splat_cbf"]
    ac = from_dict(AblationConfig, _json(to_dict(AblationConfig())))
    assert [m.tag for m in ac.modes][:2] == ["adaptive", "fixed0.05"]


def test_ablation_has_both_cost_weightings_on_one_plan():
    from kinova_splat.experiments.compare import ablation_jobs

    ac = AblationConfig(seeds=[0, 1], protocol=quick_config())
    plans = {("fisherrf", 0): "plan0", ("fisherrf", 1): "plan1"}
    jobs = {(j.tag, j.seed): j for j in ablation_jobs(ac, plans)}
    assert ac.protocol.filter.weighting == "operational"  # OSCBF's, the default
    for seed in (0, 1):
        ident, adapt = jobs[("adaptive_identity", seed)], jobs[("adaptive", seed)]
        assert ident.config.filter.weighting == "identity"
        assert adapt.config.filter.weighting == "operational"
        assert ident.config.slack_mode == adapt.config.slack_mode == "adaptive"
        assert ident.plan is adapt.plan == plans[("fisherrf", seed)]
    assert jobs[("fixed0.5", 0)].config.xi_fixed == 0.5


# ---------------------------------------------------------------------------- strictness
def test_unknown_keys_name_the_dotted_path_and_the_valid_keys():
    with pytest.raises(ConfigError) as e:
        from_dict(ShelfConfig, {"mapper": {"n_iter": 3}})
    msg = str(e.value)
    assert "'mapper.n_iter'" in msg and "valid keys at 'mapper'" in msg
    assert "n_iters" in msg and "seed_stride" in msg and "\n" not in msg
    with pytest.raises(ConfigError, match=r"'barriers\.splat_cbf\.1\.kind'.*name, params"):
        from_dict(Outer, {"barriers": {"splat_cbf": [{"name": "a"}, {"kind": "b"}]}})
    with pytest.raises(ConfigError, match="at the top level: label, inner"):
        from_dict(Outer, {"nope": 1})
    assert isinstance(ConfigError("x"), KinovaSplatError)


@pytest.mark.parametrize(
    ("data", "path", "expected", "got"),
    [
        ({"width": "80"}, "width", "int", "str '80'"),
        ({"width": 80.0}, "width", "int", "float 80.0"),
        ({"filter": {"next_state_check": 1}}, "filter.next_state_check", "bool", "int 1"),
        ({"iterations": True}, "iterations", "int", "bool True"),
        ({"mapper": {"fisher_resolution": [40.5, 30]}}, "mapper.fisher_resolution.0", "int", ""),
        ({"region_lower": 0.5}, "region_lower", "tuple", "float 0.5"),
        ({"filter": {"task_frame": 4}}, "filter.task_frame", "str | null", "int 4"),
    ],
)
def test_wrong_types_name_path_expected_type_and_value(data, path, expected, got):
    with pytest.raises(ConfigError) as e:
        from_dict(ShelfConfig, data)
    assert str(e.value).startswith(f"{path}: expected {expected}, got {got}")


def test_ints_are_floats_and_post_init_checks_become_config_errors():
    assert from_dict(ShelfConfig, {"xi_fixed": 2}).xi_fixed == 2.0
    assert isinstance(from_dict(ShelfConfig, {"xi_fixed": 2}).xi_fixed, float)
    with pytest.raises(ConfigError, match=r"^mapper: depth_weight"):
        from_dict(ShelfConfig, {"mapper": {"depth_weight": 1.5}})
    with pytest.raises(ConfigError, match="ratio must lie"):
        set_value(Checked(), "ratio", 2.0)


# ---------------------------------------------------------------------------- --set
def test_set_nested_fields_tuples_and_json_values():
    cfg = quick_config()
    new = apply_overrides(
        cfg,
        [
            "filter.velocity_scale=0.5",
            "region_lower=[0.6,-0.3,0.1]",
            "mapper.fisher_resolution.0=20",
            "barriers.splat_cbf.perception.threads=null",
            "filter.next_state_check=false",
            "slack_mode=hard",
            "scene=123",  # JSON reads a number, the field wants text: the raw string
        ],
    )
    assert new.filter.velocity_scale == 0.5 and cfg.filter.velocity_scale != 0.5  # a copy
    assert "threads" not in cfg.barriers["splat_cbf"][-1].params
    assert new.region_lower == (0.6, -0.3, 0.1) and new.mapper.fisher_resolution == (20, 30)
    assert new.barriers["splat_cbf"][-1].params["threads"] is None
    assert new.filter.next_state_check is False and new.slack_mode == "hard"
    assert new.scene == "123"
    assert cfg.mapper.fisher_resolution == (40, 30)


def test_set_reaches_spec_lists_by_name_into_params():
    cfg = Outer()
    a = apply_overrides(cfg, ["barriers.splat_cbf.perception.info_ratio=0.9"])
    b = apply_overrides(cfg, ["barriers.splat_cbf.perception.params.info_ratio=0.9"])
    assert a == b and a.barriers["splat_cbf"][1].params == {"info_ratio": 0.9}
    assert cfg.barriers["splat_cbf"][1].params == {"info_ratio": 0.8}
    c = apply_overrides(
        cfg,
        [
            "barriers.splat_cbf.0.params.gamma=2",  # by index; a new parameter
            "barriers.safety_only.joint_limits.name=limits",  # the element's own field
            "layers.1.steps=7",
            'barriers.splat_cbf=[{"name":"joint_limits"}]',
            "extra.k=[3]",
            'extra.new={"x": 1}',
            "tags.0=z",
        ],
    )
    assert c.barriers["splat_cbf"] == [Spec("joint_limits")]
    assert c.barriers["safety_only"] == [Spec("limits")]
    assert c.layers[1] == Inner(gain=2.0, steps=7) and c.extra == {
        "k": [3],
        "n": None,
        "new": {"x": 1},
    }
    assert c.tags == ["z", "b"]
    d = apply_overrides(cfg, ["barriers.splat_cbf.0.params.gamma=2"])
    assert d.barriers["splat_cbf"][0].params == {"gamma": 2}


def test_set_rejects_unknown_keys_and_bad_values():
    cfg = Outer()
    cases = [
        (
            "inner.gian=1",
            r"unknown key 'inner\.gian' \(did you mean 'gain'\?\); valid keys at "
            r"'inner': gain, steps, size, lookahead",
        ),  # fmt: skip
        (
            "barriers.splat_cbf.percept.info_ratio=1",
            r"unknown element 'barriers\.splat_cbf\."
            r"percept'.*joint_limits, perception",
        ),  # fmt: skip
        ("barriers.nope.x.y=1", r"unknown key 'barriers\.nope'.*safety_only, splat_cbf"),
        ("layers.5.steps=1", r"index 'layers\.5' out of range: 'layers' has 2 items"),
        ("inner.steps=2.5", r"inner\.steps: expected int, got float 2\.5"),
        ("inner.steps=abc", r"inner\.steps: expected int, got str 'abc'"),
        ("inner.size=[1,2,3]", r"inner\.size: expected tuple\[int, int\] \(2 items\)"),
        ("barriers.splat_cbf.0=3", r"barriers\.splat_cbf\.0: expected Spec"),
        ("label", r"expected KEY=VALUE"),
        ("label.x=1", r"cannot set 'label\.x'"),
    ]
    for text, pattern in cases:
        with pytest.raises(ConfigError, match=pattern):
            apply_overrides(cfg, [text])


def test_fallback_prefix_for_protocol_keys():
    cc = CompareConfig(protocol=quick_config())
    sets = ["filter.velocity_scale=0.5", "seeds=[4]", "protocol.width=40"]
    new = apply_overrides(cc, sets, fallback="protocol")
    assert new.protocol.filter.velocity_scale == 0.5 and new.seeds == [4]
    assert new.protocol.width == 40 and new.protocol.height == 60  # the rest kept
    with pytest.raises(ConfigError, match="valid keys at the top level: selectors, controllers"):
        apply_overrides(cc, ["nope=1"], fallback="protocol")
    with pytest.raises(ConfigError, match="iterations"):  # the list names protocol keys too
        apply_overrides(cc, ["iteration=1"], fallback="protocol")


# ---------------------------------------------------------------------------- files
def test_merge_is_partial_and_files_load(tmp_path):
    base = CompareConfig(protocol=quick_config())
    merged = merge(base, {"protocol": {"iterations": 2, "mapper": {"n_iters": 1}}, "seeds": [1]})
    assert merged.protocol.iterations == 2 and merged.protocol.mapper.n_iters == 1
    assert merged.protocol.width == 80 and merged.protocol.mapper.fisher_resolution == (40, 30)
    assert merge(base, {"width": 40}, fallback="protocol").protocol.width == 40

    toml = tmp_path / "c.toml"
    toml.write_text(
        "seeds = [0, 1]\n[protocol]\niterations = 2\nregion_lower = [0.6, -0.3, 0.1]\n"
        "[protocol.filter]\nvelocity_scale = 0.5\n"
    )
    cfg = load_config(CompareConfig, toml)
    assert cfg.seeds == [0, 1] and cfg.protocol.filter.velocity_scale == 0.5
    assert cfg.protocol.region_lower == (0.6, -0.3, 0.1)
    js = tmp_path / "c.json"
    js.write_text(json.dumps(to_dict(cfg)))
    assert to_dict(load_config(CompareConfig, js)) == to_dict(cfg)

    bad = tmp_path / "bad.toml"
    bad.write_text("[protocol.filter]\nvelocity = 0.5\n")
    with pytest.raises(ConfigError, match=r"'protocol\.filter\.velocity'.*velocity_scale"):
        load_config(CompareConfig, bad)
    with pytest.raises(ConfigError, match="not found"):
        read_config_file(tmp_path / "missing.json")
    (tmp_path / "c.yaml").write_text("a: 1")
    with pytest.raises(ConfigError, match=r"\.json or \.toml"):
        read_config_file(tmp_path / "c.yaml")
    (tmp_path / "broken.json").write_text("{")
    with pytest.raises(ConfigError, match="broken.json"):
        read_config_file(tmp_path / "broken.json")


def test_paper_preset_drops_only_the_unknown_space_row(monkeypatch, tmp_path):
    """``--config paper``: the paper's barrier lists are the defaults less unknown_space
    (a local file of the same name would win; none here)."""
    from kinova_splat.cbf.registry import DEFAULT_BARRIERS
    from kinova_splat.config import merge, presets

    monkeypatch.chdir(tmp_path)
    assert "paper" in presets()
    cfg = merge(CompareConfig(), read_config_file("paper"), fallback="protocol")
    for name, specs in DEFAULT_BARRIERS.items():
        want = [s.name for s in specs if s.name != "unknown_space"]
        assert [s.name for s in cfg.protocol.barriers[name]] == want
        assert "unknown_space" in [s.name for s in specs]
    # the paper's filter: no trust region, the raw slack weight, where the protocol's
    # defaults have both; neither has a command-rate weight
    f, d = cfg.protocol.filter, CompareConfig().protocol.filter
    assert (f.soft_trust, f.rate_weight, f.soft_scale) == (False, 0.0, "raw")
    assert (d.soft_trust, d.rate_weight, d.soft_scale) == (True, 0.0, "command")
    with pytest.raises(ConfigError, match="packaged presets: .*paper"):
        read_config_file("no_such_preset")
