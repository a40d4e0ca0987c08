"""The engine: owns the env, the agent and their RNGs; steps, runs episodes, keeps metrics.

A UI never trains and a trainer thread never touches a widget. The trainer calls :meth:`run`
(or :meth:`step` for a hand step); the session publishes an immutable :class:`Snapshot` at most
``publish_hz`` times a second into ``session.snapshot``, which a UI polls. Hyperparameter changes
from another thread are validated at once and applied between two steps.
"""

from __future__ import annotations

import math
import threading
import time
from collections import deque
from typing import Any, Callable, Mapping, Sequence

import numpy as np

from rlplay.core import agents
from rlplay.core.agents import loading
from rlplay.core.agents.base import Agent, Transition, Update, World
from rlplay.core.envs import make_env, step_limit
from rlplay.core.errors import RlplayError
from rlplay.core.optimum import Optimum, Report, Reporter, for_env
from rlplay.core.params import recorded, specs, with_value
from rlplay.core.run.agent_file import load_session, write_agent_file
from rlplay.core.run.evaluation import CHECKPOINT, FINAL, EvalPlan, EvalRecord, Evaluations, episode_seed, eval_plan
from rlplay.core.run.greedy import EVAL_CAP, play_greedy, play_until_decided
from rlplay.core.run.metrics import EpisodeRecord, RunStats
from rlplay.core.run.restarts import restart_if_stalled
from rlplay.core.run.snapshot import Snapshot, StepResult, frozen, learning_progress
from rlplay.core.run.user_code import Failure, raised, retry
from rlplay.core.world.scenes import Scene

TRAIL_LENGTH = 400


def _stopper(stop: Callable[[], bool] | threading.Event | None) -> Callable[[], bool]:
    if stop is None:
        return lambda: False
    if isinstance(stop, threading.Event):
        return stop.is_set
    return stop


class Session:
    def __init__(self, scene: Scene, algo: str | None = None, params: Mapping[str, Any] | None = None,
                 seed: int | None = None) -> None:
        self.scene = scene
        self.algo = agents.require(algo or scene.algo)
        cls = agents.agent_class(self.algo)
        # A scene's preset belongs to its own algorithm; another algorithm keeps the settings it shares.
        preset = dict(scene.agent) if self.algo == scene.algo else {
            k: v for k, v in scene.agent.items() if k in specs(cls.Config)}
        preset.update(params or {})
        self.params = preset  # what was asked for, for saving and resetting
        config = agents.make_config(self.algo, preset)
        self.seed = scene.seed if seed is None else int(seed)
        self.env = make_env(scene, discrete_obs=cls.tabular)
        self.step_limit = step_limit(self.env)
        self.world = World.of_env(self.env, scene.box)
        # Independent streams for env and agent, both from the one seed.
        env_seed, agent_seed = np.random.SeedSequence(self.seed).generate_state(2)
        self.agent_seed = int(agent_seed)  # a reloaded agent class starts from the same seed
        self.agent: Agent = cls(self.world, config, seed=self.agent_seed)
        self.failed: Failure | None = None  # the step the agent's code raised in, to retry (user_code.retry)
        self._tracks_trail = self.world.n_states is not None  # discrete states: keep the episode's trail
        self._env_seed = int(env_seed)
        self.stats = RunStats()
        self.evaluations = Evaluations(eval_plan(scene))
        self.total_steps = 0
        self._pending: list[tuple[str, Any]] = []
        self._lock = threading.Lock()
        self._version = 0
        self._rate = 0.0
        # Set by the UI thread, read by the trainer: obs -> the states on screen (None: all); compare with π*?
        self.watch: Callable[[Any], Sequence[int]] | None = None
        self.report_optimum = False
        self.known_optimum: Optimum | None = None
        self._offered: Optimum | None = None  # set by another thread (a reference assignment), taken up by the next snapshot
        self._reports = Reporter()
        self._start_episode(seed=self._env_seed)
        self.snapshot: Snapshot = self._make_snapshot(None)

    # --- episodes --------------------------------------------------------------------------
    def _start_episode(self, seed: int | None = None) -> None:
        self.obs, _ = self.env.reset(seed=seed)
        self.episode_steps = 0
        self.episode_return = 0.0
        self._loss_sum = 0.0
        self._loss_n = 0
        self.trail: deque[int] = deque(maxlen=TRAIL_LENGTH)
        self._actor = "agent"  # "human" once a person has taken a step of this episode
        if self._tracks_trail:
            self.trail.append(int(self.obs))

    def _finish_episode(self, t: Transition, update: Update, info: Mapping[str, Any] | None = None) -> EpisodeRecord:
        record = EpisodeRecord(
            episode=self.stats.episodes + 1, ret=self.episode_return, length=self.episode_steps,
            epsilon=self.agent.epsilon, steps=self.total_steps, terminated=t.terminated,
            loss=self._loss_sum / self._loss_n if self._loss_n else None, actor=self._actor,
            optimal=info.get("optimal") if info else None,
        )
        self.stats.add(record)
        try:
            self.agent.end_episode()
        except Exception as exc:
            raise raised(self, "end_episode", exc, t, update, record)
        self._start_episode()
        return record

    # --- stepping --------------------------------------------------------------------------
    def step(self, action: int | None = None) -> StepResult:
        """One env step with learning: exactly what training does, with what happened returned.
        ``action``: a person's, taken and learned from exactly as if the agent had chosen it."""
        if self._pending:
            self._apply_pending()
        if self.evaluations.due(self.total_steps):  # one a pause cut short
            self.evaluate_now()
        result = (self.failed and retry(self)) or self._step(action)
        if self.evaluations.due(self.total_steps):
            self.evaluate_now()
        self.snapshot = self._make_snapshot(result)
        return result

    def _step(self, chosen: int | None = None) -> StepResult:  # chosen: a person's action (the agent is told)
        obs, action, t = self.obs, None, None
        try:  # free until something raises (3.11): the agent's own errors are caught at no cost
            if chosen is None:
                action = self.agent.act(obs)
            else:
                self.agent.taken_over()
                action, self._actor = int(chosen), "human"
            next_obs, reward, terminated, truncated, info = self.env.step(action)
            t = Transition(obs, action, float(reward), next_obs, bool(terminated), bool(truncated))
            update = self.agent.learn(t)
        except Exception as exc:  # the env's errors (action set, no transition yet) are not the agent's
            raise raised(self, "act" if action is None else "learn" if t is not None else None, exc, t)
        return self._learned(t, update, "agent" if chosen is None else "human", info)

    def _learned(self, t: Transition, update: Update, actor: str = "agent", info: Mapping[str, Any] | None = None) -> StepResult:
        """The rest of a step, once the agent has learned from ``t``; ``info``: the env's, for the record."""
        next_obs = t.next_obs
        if update.loss is not None:
            self._loss_sum += update.loss
            self._loss_n += 1
        self.total_steps += 1
        self.episode_steps += 1
        self.episode_return += t.reward
        if t.terminated or t.truncated:
            return StepResult(t, update, self._finish_episode(t, update, info), actor)
        self.obs = next_obs
        if self._tracks_trail:
            self.trail.append(int(next_obs))
        return StepResult(t, update, None, actor)

    def run(self, stop: Callable[[], bool] | threading.Event | None = None, *, episodes: int | None = None,
            steps: int | None = None, on_episode: Callable[[EpisodeRecord], None] | None = None,
            on_eval: Callable[[EvalRecord], None] | None = None,
            publish_hz: float = 30.0, rate: float | None = None) -> int:
        """Train until ``stop`` says so, or ``episodes`` more episodes end, or ``steps`` more steps,
        or (with the plan's ``stop_on_solved``) an evaluation reaches the solved level.

        ``rate`` (steps per second) slows training down to be watched; None is flat out.
        ``stop`` is checked at least every 64 steps and at every episode end. Evaluations due by
        the plan run between steps; their time is not training time. Returns steps taken.
        """
        should_stop = _stopper(stop)
        period = 1.0 / publish_hz if publish_hz > 0 else math.inf
        self.agent.progress = learning_progress(self, should_stop, period) if publish_hz > 0 else None
        nap = threading.Event().wait
        evals = self.evaluations
        start_steps, start_episodes = self.total_steps, self.stats.episodes
        eval_seconds_before = evals.seconds
        t0 = last_publish = time.perf_counter()
        done = 0

        def evaluate_if_due() -> None:
            if evals.due(self.total_steps):
                record = self.evaluate_now(should_stop)
                if record is not None and on_eval is not None:
                    on_eval(record)

        evaluate_if_due()  # one a pause cut short runs first, at the step it was due
        if self.failed is not None:  # the step the agent's code raised in, before any other
            retry(self)
        wake = time.perf_counter()  # slow motion's next step
        while not should_stop() and not evals.stop_now:
            chunk = 1 if rate else 64
            if evals.next_at is not None:  # end the chunk on the step an evaluation is due
                chunk = max(1, min(chunk, evals.next_at - self.total_steps))
            budget_reached = False
            for _ in range(chunk):
                if self._pending:
                    self._apply_pending()
                result = self._step()
                done += 1
                if result.episode is not None:
                    if on_episode is not None:
                        on_episode(result.episode)
                    if episodes is not None and self.stats.episodes - start_episodes >= episodes:
                        budget_reached = True
                        break
                    if should_stop():
                        break
                if steps is not None and done >= steps:
                    budget_reached = True
                    break
            evaluate_if_due()
            if budget_reached:
                break
            now = time.perf_counter()
            if now - last_publish >= period:
                self._rate = done / max(now - t0 - (evals.seconds - eval_seconds_before), 1e-9)
                self.snapshot = self._make_snapshot(None, watched=True)
                last_publish = now
            if rate:  # slow motion on a schedule (a late wake made up, up to 0.25 s), napping in short slices
                wake = max(wake + 1.0 / rate, time.perf_counter() - 0.25)
                while not should_stop() and (left := wake - time.perf_counter()) > 0:
                    nap(min(left, 0.02))
        elapsed = time.perf_counter() - t0 - (evals.seconds - eval_seconds_before)
        if done and elapsed > 0:
            self._rate = done / elapsed
        self.snapshot, self.agent.progress = self._make_snapshot(None), None
        return self.total_steps - start_steps

    # --- hyperparameters -------------------------------------------------------------------
    def set_hyperparameter(self, name: str, value: Any) -> Any:
        """Validate now (raises HyperparameterError), apply between the next two steps. Thread-safe."""
        checked = with_value(self.agent.config, name, value, running=True)
        value = getattr(checked, name)
        with self._lock:
            self._pending.append((name, value))
        return value

    def _apply_pending(self) -> None:
        with self._lock:
            pending, self._pending = self._pending, []
        for name, value in pending:
            self.agent.set(name, value)
            self.params[name] = value
            self.stats.markers.append((self.stats.episodes, f"{name}={value:g}" if isinstance(value, float) else f"{name}={value}"))

    def hyperparameters(self) -> dict[str, Any]:
        return recorded(self.agent.config)

    # --- evaluation ------------------------------------------------------------------------
    def evaluate(self, episodes: int = 10, seed: int | None = None, *, stream: int = FINAL, first: int = 0) -> list[float]:
        """Greedy returns on a fresh env (training env and RNGs untouched), each capped at the step limit.

        Episode ``i`` resets with seed ``seed + i`` when a seed is given, else with the run's own
        seed from ``stream`` (see :mod:`rlplay.core.run.evaluation`): the after-training evaluation and
        the checkpoints while training never share an episode with each other or with training.
        """
        seeds = [seed + i if seed is not None else episode_seed(self.seed, stream, i) for i in range(first, first + episodes)]
        return play_greedy(self.agent, self._eval_env, seeds, lambda: False, self.scene.evaluation == "sampled") or []  # never stopped: always a list

    def _eval_env(self) -> Any:
        """A fresh env for greedy episodes, made as the training env was."""
        return make_env(self.scene, discrete_obs=type(self.agent).tabular)

    def evaluate_now(self, stop: Callable[[], bool] = lambda: False) -> EvalRecord | None:
        """A checkpoint evaluation by the plan, recorded (and the state kept if it is the best).

        Stopped part-way (a pause, quitting): nothing is recorded and it stays due, so it runs
        again, on the same seeds, with the same result, when training goes on.
        """
        evals = self.evaluations
        t0 = time.perf_counter()
        seeds = [episode_seed(self.seed, CHECKPOINT, i) for i in range(evals.episodes_played, evals.episodes_played + evals.plan.episodes)]
        returns = play_until_decided(self.agent, self._eval_env, seeds, stop, self.scene.evaluation == "sampled", evals.decider)
        if returns is None:
            evals.seconds += time.perf_counter() - t0
            return None
        state = self.agent.state_dict() if evals.plan.keep_best else None
        record = evals.add(returns, self.total_steps, self.stats.episodes, state)
        restart_if_stalled(self, record)
        evals.seconds += time.perf_counter() - t0
        return record

    def set_eval_plan(self, plan: EvalPlan) -> None:
        """Change when and how this session evaluates (the next evaluation counts from now)."""
        self.evaluations.set_plan(plan, self.total_steps)

    def restore_best(self) -> EvalRecord | None:
        """Put back the learned state of the best evaluation, if one was kept; the record, or None."""
        evals = self.evaluations
        if evals.best_state is None:
            return None
        self.agent.load_state_dict(evals.best_state)
        self.snapshot = self._make_snapshot(None)
        return evals.kept

    # --- the exact optimum -----------------------------------------------------------------
    @property
    def gamma(self) -> float:
        return float(getattr(self.agent.config, "gamma", 1.0))

    def optimum(self, stop: Callable[[], bool] | None = None, gamma: float | None = None) -> Optimum | None:
        """The exact optimum for ``gamma`` (None: the agent's γ) — None: no model, or stopped; once per
        world and γ, never on a UI thread. It reads only what never changes: any thread may ask."""
        gamma = self.gamma if gamma is None else gamma
        return for_env(self.env, gamma, self.step_limit or EVAL_CAP, key=(self.scene.source, self.scene.text), stop=stop)

    def offer_optimum(self, found: Optimum) -> None:
        """An optimum found beside training (another thread): the next snapshot takes it up."""
        self._offered = found

    # --- snapshots -------------------------------------------------------------------------
    def _make_snapshot(self, last_step: StepResult | None, watched: bool = False) -> Snapshot:
        """``watched`` (training): copy only the states the UI shows; on a big world a full copy costs more than the steps."""
        self._version += 1
        if self._offered is not None:
            self.known_optimum, self._reports, self._offered = self._offered, Reporter(), None
        stats = self.stats
        watch = self.watch if watched else None
        try:
            view = self.agent.view(self.obs) if watch is None else self.agent.view(self.obs, states=watch(self.obs))
        except Exception as exc:
            raise raised(self, "view", exc)
        for array in (view.q_table, view.values, view.greedy, view.policy, view.surface):
            if array is not None:
                array.flags.writeable = False  # agents hand out copies; readers must not edit them
        return Snapshot(
            version=self._version, scene=self.scene.name, algo=self.algo, seed=self.seed,
            episodes=stats.episodes, steps=self.total_steps, episode_steps=self.episode_steps,
            episode_return=self.episode_return, obs=frozen(self.obs),
            last_return=stats.last.ret if stats.last else None, mean_return_100=stats.mean_recent,
            best_return=stats.best if stats.last else None, epsilon=self.agent.epsilon,
            steps_per_second=self._rate, hyperparameters=self.agent.hyperparameters(),
            view=view, trail=tuple(self.trail), history=stats.history.points(),
            markers=tuple(stats.markers), human_returns=tuple(stats.human), last_step=last_step, raw_obs=self._raw_obs(),
            world=shown() if (shown := getattr(self.env.unwrapped, "view_extra", None)) else {},
            evaluations=self.evaluations.points(), solved_at_steps=self.evaluations.solved_at_steps,
            best_eval=self.evaluations.best, keeps_best=self.evaluations.plan.keep_best,
            kept_eval=self.evaluations.kept, optimum=self.known_optimum,
            optimum_report=self._optimum_report(watched),
        )

    def _optimum_report(self, watched: bool) -> Report | None:
        opt = self.known_optimum
        if not self.report_optimum or opt is None or opt.gamma != self.gamma:
            return None
        return self._reports.get(opt, self.agent, fresh=not watched)

    def _raw_obs(self) -> Any:
        raw = getattr(self.env, "last_raw", None)  # only a discretised env has one
        return frozen(np.asarray(raw, dtype=np.float64)) if raw is not None else None

    def publish(self) -> Snapshot:
        """Make a fresh snapshot now (e.g. after a change while paused)."""
        if self._pending:
            self._apply_pending()
        self.snapshot = self._make_snapshot(self.snapshot.last_step)
        return self.snapshot

    def restore_counters(self, episodes: int, steps: int) -> None:
        """Carry on a loaded agent's episode and step counts (its return history is not saved)."""
        self.stats.episodes = episodes
        self.total_steps = steps
        self.evaluations.schedule(steps)

    def policy_update(self) -> str:
        """Policy iteration's greedy improvement now, before evaluation has converged (the u key)."""
        update = getattr(self.agent, "policy_update", None)
        if update is None:
            raise RlplayError(f"{self.algo} has no policy update; policy-iteration has")
        note = update().note
        self.publish()
        return note

    has_policy_update = property(lambda self: hasattr(self.agent, "policy_update"))

    def close(self) -> None:
        self.env.close()
    # --- save and load ---------------------------------------------------------------------
    def save(self, path: str, *, best: bool = False) -> None:
        """Write the agent to ``path``; ``best``: the best evaluation's kept state instead, if there is one."""
        evals = self.evaluations
        use_best = best and evals.best_state is not None
        state = evals.best_state if use_best else self.agent.state_dict()
        episodes, steps = evals.best_counters if use_best else (self.stats.episodes, self.total_steps)
        meta = {
            **loading.recorded(self.algo), "seed": self.seed, "hyperparameters": self.agent.hyperparameters(), "params": self.params,
            "scene": {"name": self.scene.name, "source": self.scene.source, "text": self.scene.text},
            "counters": {"episodes": episodes, "steps": steps},
        }
        write_agent_file(path, meta, state)

    @classmethod
    def load(cls, path: str, algo: str | None = None) -> "Session":
        """A session around a saved agent (AgentFileError for anything that is not one).

        ``algo``: another algorithm, started fresh on the saved scene and given the saved state
        (``policy-evaluation`` evaluates the saved agent's greedy policy).
        """
        session = load_session(cls, path, algo)
        session.loaded_from = (path, algo)  # a worker process loads it again from there
        return session
