"""Semi-gradient TD(0) prediction (Sutton & Barto, section 9.3; Figure 9.2, left).

    w ← w + α [R + γ v̂(S', w) − v̂(S, w)] ∇v̂(S, w)

The target leans on the estimate itself and its gradient is ignored ("semi-gradient"), so with
linear features it converges not to the best fit but near it: to the TD fixed point (section 9.4),
which the figure's check computes exactly from the model.
"""

from __future__ import annotations

from rlplay.core.agents.base import Transition, Update
from rlplay.core.agents.linear_prediction import LinearPrediction


class SemiGradientTD(LinearPrediction):
    algo = "semi-gradient-td"
    summary = "semi-gradient TD(0) prediction with linear features"
    update_rule = "w ← w + α[r + γ v̂(s') − v̂(s)] x(s)"

    def learn(self, t: Transition) -> Update:
        s = int(t.obs)
        before = self.value(s)
        target = t.reward + (0.0 if t.terminated else self.config.gamma * self.value(int(t.next_obs)))
        error = target - before
        self.w += self.config.alpha * error * self.x[s]
        return Update("td", target, error, before, self.value(s))
