"""Every shipped config file loads and validates, and its base chain resolves: a typo in a key or a
value fails here rather than hours into a run."""

from pathlib import Path

import pytest

from rfsg.config import load_config

ROOT = Path(__file__).resolve().parents[1] / "configs"
CONFIGS = sorted(ROOT.rglob("*.yaml"))


def test_configs_are_found():
    assert len(CONFIGS) > 30


@pytest.mark.parametrize("path", CONFIGS, ids=lambda p: str(p.relative_to(ROOT)))
def test_config_loads(path):
    cfg = load_config(str(path), [])
    assert cfg.env.version in ("v0", "v1")


def test_grounded_arms_differ_only_where_they_say():
    from rfsg.config import config_to_dict

    root = ROOT / "il" / "grounded"

    def flat(name):
        out = {}
        for section, values in config_to_dict(load_config(str(root / f"{name}.yaml"), [])).items():
            for k, v in (values.items() if isinstance(values, dict) else [("", values)]):
                out[f"{section}.{k}"] = v
        return out

    today, visible, switch = flat("today"), flat("visible_stop"), flat("stop_switch")
    diff = lambda a, b: sorted(k for k in a if a[k] != b[k] and k != "train.run_dir")  # noqa: E731
    assert diff(today, visible) == ["env.expert_stop_heading", "env.near_start_fraction", "env.stop_label_angle"]
    assert diff(visible, switch) == ["model.stop_switch"]
    # session 10's pair from film_grounded_64_v2: the searching expert with the view rule against the plain one
    assert diff(flat("film_continue_v2"), flat("film_search_view")) == ["env.expert", "env.search_view_yaw"]
    assert diff(flat("film_search_view"), flat("film_search_view_near")) == ["env.search_seen_within"]
    pre = ROOT / "pretrain"
    dense = config_to_dict(load_config(str(pre / "film_64_dense_snapshot.yaml"), []))
    aligned = config_to_dict(load_config(str(pre / "film_64_aligned_snapshot.yaml"), []))
    assert {k for k in dense["pretrain"] if dense["pretrain"][k] != aligned["pretrain"][k]} == {"shared_view_yaw"}
    assert {s for s in dense if s not in ("pretrain", "train") and dense[s] != aligned[s]} == set()


def test_component_ablation_arms_add_one_component_each():
    from rfsg.config import config_to_dict

    root = ROOT / "ablations" / "grounded"

    def flat(name):
        d = config_to_dict(load_config(str(root / f"{name}.yaml"), []))
        return {f"{s}.{k}": v for s, vals in d.items() if isinstance(vals, dict) for k, v in vals.items()}

    skip = ("train.run_dir", "train.init_from")
    diff = lambda a, b: sorted(k for k in a if a[k] != b[k] and k not in skip)  # noqa: E731
    il = [flat(f"il_{a}") for a in ("baseline", "fusion", "fusion_distill", "full")]
    assert diff(il[0], il[1]) == ["model.fusion"]
    assert diff(il[1], il[2]) == ["model.distill"]
    assert diff(il[2], il[3]) == ["env.detections", "model.node_encoder", "model.scene_graph"]
    pre = [flat(f"pretrain_{a}") for a in ("baseline", "fusion", "fusion_distill")]
    assert diff(pre[0], pre[1]) == ["model.fusion"] and diff(pre[1], pre[2]) == ["model.distill"]
    assert {p["pretrain.steps"] for p in pre} == {1000} and {a["train.total_frames"] for a in il} == {81920}
    assert il[3]["model.graph_scale"] == "backbone"
