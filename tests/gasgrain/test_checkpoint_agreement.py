"""Decomposed runs resume every rank from the same step, and with the same scene.

Ranks write their own checkpoints one after another, so a run killed between two
ranks' writes leaves them a checkpoint apart; resuming them at
different steps would leave them waiting on each other's collectives for ever. Each
rank keeps its previous checkpoint, and all resume from the newest step every rank
holds. Ranks synchronise at every coupled step, so they can never be more than one
checkpoint apart; a folder that says otherwise is refused on all ranks, by name.
"""

import pytest

from tests.support.processes import CASES

CASE = CASES / "checkpoint_agreement_case.py"


@pytest.mark.parametrize("scenario, step", [("one_apart", 25), ("mid_rotation", 50)])
def test_ranks_resume_from_the_newest_step_all_hold(run_case, tmp_path, scenario, step):
    result = run_case(CASE, 2, str(tmp_path), scenario)
    assert result["steps"] == [step, step]
    assert result["tags"] == [f"r0s{step}", f"r1s{step}"]  # the records of that step


def test_ranks_without_a_common_step_are_refused_on_every_rank(run_case, tmp_path):
    result = run_case(CASE, 2, str(tmp_path), "two_apart")
    assert len(result["error"]) == 2
    assert all("no common step" in e and "delete run.ckpt*" in e for e in result["error"])


def test_a_serial_run_resumes_from_its_newest_checkpoint(run_case, tmp_path):
    result = run_case(CASE, 1, str(tmp_path), "one_apart")
    assert result["steps"] == [50] and result["tags"] == ["r0s50"]


def test_only_rank_0_reads_the_scene_it_rewrites(run_case, tmp_path):
    """A resumed study rewrites scene.json on rank 0; another rank reading it meanwhile
    could find it cut short, stop alone and leave rank 0 waiting. So rank 0 reads it
    and every rank gets its scene, or its refusal; here the other rank's read fails."""
    result = run_case(CASES / "resume_scene_case.py", 2, str(tmp_path))
    assert len(result["errors"]) == 2 and result["errors"][0] == result["errors"][1]
    assert "contact.restitution" in result["errors"][0]
