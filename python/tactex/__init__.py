"""tactex: task-driven tactile exploration, from Python.

A robot hand localizes an object on a table by touch: a grid belief over its pose
(x, y, theta), a filter that updates it with what each action felt, policies that choose the
next action, and simulated worlds (MuJoCo physics, or the estimator's own geometry) to act in.
The classes are bindings of the C++ library; docs/python.md describes them, and
examples/python_policy.py drives the filter and a world from a policy written in Python.

Bad input raises tactex.Error (a ValueError) with the library's one-line message.
"""

from tactex._tactex import (  # noqa: F401
    ActionTruth,
    Belief,
    CandidateScore,
    ContactReading,
    Decision,
    EpisodeConfig,
    EpisodeGroup,
    EpisodeResult,
    EpisodeStep,
    Error,
    Filter,
    GoalRegion,
    GraspResult,
    Grid,
    Mean,
    MotionObservation,
    Object,
    ObjectLibrary,
    Observation,
    Policy,
    Pose,
    Proportion,
    ResultSet,
    SimulationDiverged,
    Task,
    TrialRecord,
    Uncertainty,
    UpdateResult,
    World,
    Wrt,
    prior_belief,
    read_results,
    summarize_episodes,
)

__all__ = [name for name in dir() if not name.startswith("_")]
