"""A person's steps: learned from exactly as the agent's own; marked in the metrics; agent steps unchanged."""

import json

import pytest

from rlplay.core.run.session import Session
from rlplay.core.world.scenes import load_scene

UP, RIGHT, DOWN, LEFT = range(4)
EDGE = [UP] + [RIGHT] * 11 + [DOWN]  # the cliff's optimal path: 13 steps, return -13


@pytest.mark.parametrize("algo", ["q-learning", "sarsa", "expected-sarsa", "dyna-q", "monte-carlo", "sarsa-lambda"])
def test_a_human_step_makes_the_same_update_as_the_agent_choosing_that_action(algo):
    """Two sessions on the same seed in lockstep: in one the agent chooses; in the other a person is
    given that same choice (the agent's draw made by hand first, so both random streams stay equal)."""
    agent_run, human_run = (Session(load_scene("dp-gridworld"), algo=algo, seed=3) for _ in range(2))
    for _ in range(400):
        mine = agent_run.step()
        assert human_run.agent.act(human_run.obs) == mine.transition.action
        theirs = human_run.step(action=mine.transition.action)
        assert (theirs.transition, theirs.update) == (mine.transition, mine.update)
        assert (theirs.actor, mine.actor) == ("human", "agent")
    assert agent_run.agent.q == human_run.agent.q and agent_run.stats.episodes > 0


def test_q_learning_learns_from_the_cliff_walked_by_hand():
    session = Session(load_scene("cliff"), algo="q-learning", seed=0)
    before = [row[:] for row in session.agent.q]
    for action in EDGE:
        result = session.step(action=action)
        assert result.update.kind == "td" and result.actor == "human"
    record = result.episode
    assert record is not None and record.ret == -13 and record.length == 13 and record.actor == "human"
    assert record.to_json()["actor"] == "human"
    assert session.agent.q != before
    assert session.agent.q[35][DOWN] == pytest.approx(0.5 * -1.0)  # α 0.5 toward the goal's reward
    assert session.snapshot.human_returns == ((1, -13.0),)


def test_an_agent_s_own_episodes_keep_their_metrics_bytes():
    a, b = Session(load_scene("cliff"), seed=1), Session(load_scene("cliff"), seed=1)
    lines_a, lines_b = [], []
    a.run(episodes=5, publish_hz=0, on_episode=lambda r: lines_a.append(json.dumps(r.to_json())))
    b.run(episodes=5, publish_hz=0, on_episode=lambda r: lines_b.append(json.dumps(r.to_json())))
    assert lines_a == lines_b and all('"actor"' not in line for line in lines_a)


def test_sarsa_drops_its_planned_next_action_when_a_person_takes_over():
    session = Session(load_scene("cliff"), algo="sarsa", seed=0)
    session.step()
    assert session.agent._next is not None
    session.step(action=UP)
    assert session.agent.on_policy and session.agent._next is not None  # the update chose a new a' for s'
    session.agent.taken_over()
    assert session.agent._next is None
