"""gridppo from Python: the C++ batched Minigrid engine behind gymnasium's vector-env API and SB3's VecEnv, and the
PPO/OPPO+ trainer, evaluator and checkpoints.

    import gridppo
    env = gridppo.VectorEnv(4096, seed=1)              # gymnasium 0.29 vector API, autoreset
    gridppo.tasks()                                    # every MiniGrid-* id of Minigrid 2.3.1, and RobotToExit
    env = gridppo.VectorEnv(64, task="MiniGrid-KeyCorridorS3R1-v0")
    run = gridppo.train("phase2", seed=1, out="runs/p2")
    gridppo.evaluate("runs/p2")["success_rate"]
    gridppo.sb3.VecEnv(8)                               # SB3's VecEnv protocol (gridppo.sb3 imports SB3 lazily)

Errors: ValueError for a bad argument, key or value (the CLI's message, "did you mean" included);
FileNotFoundError for a missing run or file; gridppo.FileError (an OSError) for a corrupt one; gridppo.WriteError
for a file that cannot be written; gridppo.NonFiniteError for a diverged run; gridppo.ResetNeeded (step before
reset) and gridppo.ClosedEnvironmentError (a call after close), also gymnasium's classes of those names where
gymnasium is importable; gridppo.Error is their root.
"""
from ._gridppo import Error, FileError, NonFiniteError, WriteError
from .env_errors import ClosedEnvironmentError, ResetNeeded
from .training import Policy, RunResult, evaluate, load_checkpoint, train
from .vector_env import VectorEnv, tasks
from . import sb3

__all__ = ["VectorEnv", "tasks", "train", "evaluate", "load_checkpoint", "Policy", "RunResult", "Error", "FileError",
           "WriteError", "NonFiniteError", "ResetNeeded", "ClosedEnvironmentError", "sb3"]
