"""Named comparisons: the paper's plan-refinement ablation as ``smmp compare --preset
ablation``, its five settings resolved like stack files, its cumulative success per step
written as CSV and plotted."""

import csv

from smmp.registry import default_registry
from smmp.stack import stack_from_dict
from tests.conftest import run_cli


def test_the_ablation_preset_holds_the_papers_five_settings():
    registry = default_registry()
    preset = registry.preset("ablation")
    assert list(preset.stacks) == ["non-SMMP", "l=0 w/o DS", "l=2 w/o DS", "l=2 w/ DS", "l=4 w/ DS"]
    assert preset.problems == ("household_serve_clean",) and preset.settings == {"goal_tries": 5, "backtracks": 2}
    assert preset.trials >= 30
    refiners = {}
    for name, data in preset.stacks.items():
        stack = stack_from_dict(dict(data), registry, f"preset {name}")
        refiners[name] = stack.choices["refiner"]
    assert stack_from_dict(dict(preset.stacks["non-SMMP"]), registry, "x").choices["motion_backend"].name == "bl2"
    zero = refiners["l=0 w/o DS"].params
    assert zero["window"] == 0 and zero["order"] == "random" and zero["clusters"] == zero["candidates"]
    assert refiners["l=2 w/o DS"].params["clusters"] == refiners["l=2 w/o DS"].params["candidates"]
    with_ds = refiners["l=2 w/ DS"].params
    assert with_ds["window"] == 2 and with_ds["clusters"] < with_ds["candidates"]
    assert refiners["l=4 w/ DS"].params["window"] == 4


def test_an_unknown_preset_is_one_line_naming_the_allowed_ones():
    status, _, stderr = run_cli("compare", "--preset", "ablaton")
    assert status == 2 and stderr.strip().splitlines() == [
        "smmp: error: --preset: unknown preset 'ablaton'; allowed: ablation"]


def test_compare_with_the_preset_writes_cumulative_success_per_setting_and_step(tmp_path):
    out = tmp_path / "abl"
    status, stdout, stderr = run_cli("compare", "--preset", "ablation", "--problems", "kitchen_drawer",
                                     "--trials", "1", "--time-budget", "8", "--out", str(out))
    assert status == 0, stderr
    lines = list(csv.DictReader((out / "cumulative_success.csv").open()))
    assert {ln["method"] for ln in lines} == {"non-SMMP", "l=0 w/o DS", "l=2 w/o DS", "l=2 w/ DS", "l=4 w/ DS"}
    assert [ln["step"] for ln in lines if ln["method"] == "l=2 w/ DS"] == ["1", "2"]
    assert all(0.0 <= float(ln["cumulative_success_pct"]) <= 100.0 for ln in lines)
    assert (out / "cumulative_success.png").exists()
    # one result folder per setting, its "/" written "_" (not a nested folder)
    assert {p.name for p in (out / "results" / "kitchen_drawer").iterdir()} == {
        "non-SMMP", "l=0 w_o DS", "l=2 w_o DS", "l=2 w_ DS", "l=4 w_ DS"}
    assert stdout.count("| kitchen_drawer |") == 5
    # the run ends with itself at the paper's budget, the preset's trial count kept
    assert stdout.rstrip().endswith("smmp compare --preset ablation --problems kitchen_drawer --trials 30 "
                                    "--time-budget 300 --out results/ablation-paper")
