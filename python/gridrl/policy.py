"""gridrl.Policy: a trained policy directory (gridrl train --out DIR) as a controller."""

import json


def _policy_module():
    """gridrl._policy, the extension that links the learning (and so Torch): imported only when
    a Policy is made, so that the rest of the package needs no Torch."""
    try:
        from . import _policy
    except ImportError as e:
        raise ImportError(
            "gridrl.Policy needs the extension gridrl._policy, which is built only when gridrl "
            "is configured with -DGRIDRL_WITH_TORCH=ON (LibTorch, Debian libtorch-dev); this "
            f"gridrl has none ({e})") from e
    return _policy


class Policy:
    """The policy `gridrl train --out DIR` wrote, acting as `gridrl evaluate --controller
    policy:DIR` runs it: deterministic (the Gaussian's mean), its actions the increments of the
    environment's integral controller.

        policy = gridrl.Policy("out/run")
        actions = policy.act(obs)            # obs (num_envs, n_agents, 2) -> same shape
        env = gridrl.VectorEnv(**policy.problem, num_envs=4)    # the problem it was trained on
        gridrl.evaluate({}, policy, episodes=10)   # = gridrl evaluate --controller policy:DIR --json

    Raises ImportError when this gridrl was built without Torch, gridrl.Error naming the file
    when DIR holds no readable policy.
    """

    def __init__(self, dir):
        self._policy = _policy_module().Policy(str(dir))
        self.dir = str(dir)
        self.name = self._policy.name            # "policy:DIR", as the CLI names it
        self.load_names = list(self._policy.load_names)
        self.n_agents = self._policy.num_agents
        # The problem settings it was trained with (policy.json's "problem"): evaluate's defaults.
        self.problem = json.loads(self._policy.problem_json)

    def act(self, obs):
        """The mean actions for observations shaped (num_envs, n_agents, 2) (float64; float32 is
        converted), one row per environment, as an array of the same shape."""
        return self._policy.act(obs)

    def __call__(self, obs):
        return self.act(obs)

    def __repr__(self):
        return f"gridrl.Policy({self.dir!r})"
