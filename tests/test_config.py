import pytest

from rfsg.config import ConfigError, config_from_dict, load_config, parse_overrides


def test_defaults_are_the_paper_configuration():
    cfg = load_config()
    assert (cfg.ppo.lr, cfg.ppo.clip, cfg.ppo.num_steps, cfg.ppo.ppo_epochs, cfg.ppo.num_mini_batch) == (
        2.5e-4, 0.2, 128, 2, 2)
    assert cfg.env.success_distance == 1.0 and cfg.env.turn_angle == 30.0 and cfg.env.forward_step == 0.25


def test_unknown_key_lists_valid_keys_and_suggests():
    with pytest.raises(ConfigError) as e:
        load_config(overrides=["ppo.lrr=1e-4"])
    msg = str(e.value)
    assert "ppo.lrr" in msg and "Did you mean 'lr'" in msg and "entropy_coef" in msg


def test_unknown_section():
    with pytest.raises(ConfigError, match="Valid keys here: seed, device, env"):
        config_from_dict({"trainer": {}})


def test_type_errors_name_the_key():
    with pytest.raises(ConfigError, match="'env.resolution' must be an integer"):
        load_config(overrides=["env.resolution=abc"])
    with pytest.raises(ConfigError, match=r"'env.num_actions' must be one of \[4, 5\]"):
        load_config(overrides=["env.num_actions=3"])


def test_overrides_parse_yaml_values_and_int_to_float():
    cfg = load_config(overrides=["ppo.lr=1", "env.resolution=64", "model.distill=false"])
    assert cfg.ppo.lr == 1.0 and isinstance(cfg.ppo.lr, float)
    assert load_config(overrides=["ppo.lr=1e-4"]).ppo.lr == 1e-4  # YAML reads 1e-4 as a string
    with pytest.raises(ConfigError, match="'ppo.lr' must be a number"):
        load_config(overrides=["ppo.lr=fast"])
    assert cfg.env.resolution == 64 and cfg.model.distill is False
    assert parse_overrides(["a.b.c=[1, 2]"]) == {"a": {"b": {"c": [1, 2]}}}


def test_base_chain(tmp_path):
    (tmp_path / "base.yaml").write_text("env:\n  resolution: 64\n  max_steps: 100\nppo:\n  lr: 1.0e-3\n")
    (tmp_path / "child.yaml").write_text("base: base.yaml\nenv:\n  max_steps: 50\n")
    cfg = load_config(tmp_path / "child.yaml", ["ppo.clip=0.1"])
    assert (cfg.env.resolution, cfg.env.max_steps, cfg.ppo.lr, cfg.ppo.clip) == (64, 50, 1e-3, 0.1)


def test_missing_file():
    with pytest.raises(ConfigError, match="config file not found"):
        load_config("nope.yaml")


@pytest.mark.parametrize("module", ["rfsg.envs.config", "rfsg.envs.habitat.config", "rfsg.models.config",
                                    "rfsg.rl.config", "rfsg.eval.config", "rfsg.detect.config"])
def test_section_configs_import_first_and_raise_the_one_config_error(module):
    """No rfsg.config <-> section-config cycle: each section imports on its own in a fresh interpreter
    (without torch), and its validate() raises rfsg.errors.ConfigError, which rfsg.config re-exports."""
    import subprocess
    import sys

    code = (f"import sys, {module} as m, rfsg.errors as e\n"
            "assert 'rfsg.config' not in sys.modules and 'torch' not in sys.modules\n"
            "import rfsg.config\n"
            "assert rfsg.config.ConfigError is e.ConfigError\n")
    subprocess.run([sys.executable, "-c", code], check=True)


def test_validate_raises_config_error_from_the_leaf_module():
    import rfsg.errors

    with pytest.raises(rfsg.errors.ConfigError, match="eval.num_envs"):
        load_config(overrides=["eval.num_envs=0"])
