"""gridrl from Python: OpenDSS-exact three-phase power flow and PV-inverter control environments.

    import gridrl
    c = gridrl.Circuit.from_dss("IEEE13Nodeckt.dss"); c.solve(); c.voltages_pu
    env = gridrl.VectorEnv(num_envs=4, seed=1)          # the built-in feeder
    single = gridrl.Env(seed=1)                         # a gymnasium.Env: SB3, CleanRL
    obs, info = env.reset(seed=1)                       # obs: (4, n_agents, 2)
    obs, reward, terminated, truncated, info = env.step(actions)
    gridrl.evaluate({"delta": 0.03}, "voltvar-integral", episodes=5)   # gridrl evaluate --json
    gridrl.evaluate({}, gridrl.Policy("out/run"), episodes=5)   # --controller policy:out/run
    gridrl.compare({"pv_scale": 4}, ["none", "voltvar-integral", "oracle"])   # gridrl compare

See docs/python.md.
"""

from ._core import Circuit, Error, Regulator, SolveResult, baseline_names
from .controllers import Baseline
from .env import ENV_ID, SETTINGS, Env, VectorEnv, register
from .evaluation import compare, evaluate, simulate
from .parallel import GridParallelEnv, parallel_env
from .policy import Policy
from .spaces import Box

__all__ = ["Baseline", "Box", "Circuit", "ENV_ID", "Env", "Error", "GridParallelEnv", "Policy", "Regulator",
           "SETTINGS", "SolveResult", "VectorEnv", "baseline_names", "compare", "evaluate", "parallel_env", "simulate"]

register()  # gymnasium.make(gridrl.ENV_ID, ...) when gymnasium is installed
