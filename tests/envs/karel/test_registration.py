"""The registration table, the registry and the task files agree."""

import importlib
import pkgutil

import gymnasium as gym

import innatecoder.envs.karel.tasks as tasks_pkg
from innatecoder.envs import KAREL_ENVS, KAREL_IDS
from innatecoder.envs.karel import TASK_NAMES, KarelEnv


def test_every_table_row_is_registered():
    """Every table row is in gymnasium's registry with the 10,000-step limit."""
    assert KAREL_IDS == tuple(f"Karel-{spec.task}-v0" for spec in KAREL_ENVS)
    karel_ids = {i for i in gym.registry if i.startswith("Karel-")}
    assert karel_ids == set(KAREL_IDS)
    for spec in KAREL_ENVS:
        registered = gym.spec(spec.env_id)
        assert registered.entry_point == spec.entry_point
        assert registered.max_episode_steps == 10_000


def test_table_matches_task_names():
    """The table's task names are exactly the public TASK_NAMES."""
    assert tuple(spec.task for spec in KAREL_ENVS) == TASK_NAMES


def test_every_task_module_is_registered():
    """Each task file's env class appears in the table, and each entry resolves."""
    classes = set()
    for info in pkgutil.iter_modules(tasks_pkg.__path__):
        if info.name.startswith("_"):
            continue
        module = importlib.import_module(f"{tasks_pkg.__name__}.{info.name}")
        for value in vars(module).values():
            if (
                isinstance(value, type)
                and issubclass(value, KarelEnv)
                and value is not KarelEnv
                and value.__module__ == module.__name__
            ):
                classes.add(f"{module.__name__}:{value.__name__}")
    assert classes == {spec.entry_point for spec in KAREL_ENVS}
    names = {entry.partition(":")[2] for entry in classes}
    assert set(tasks_pkg.__all__) == names
    for name in names:
        assert getattr(tasks_pkg, name).__name__ == name


def test_paper_tasks_are_registered_tasks():
    """The paper's ten tasks are a selection of the table's task names."""
    from innatecoder.envs.karel import PAPER_TASKS

    assert len(set(PAPER_TASKS)) == len(PAPER_TASKS)
    assert set(PAPER_TASKS) <= set(TASK_NAMES)


def test_env_task_name_matches_id():
    """The env built for an id reports that id's task name."""
    for spec in KAREL_ENVS:
        assert gym.make(spec.env_id).unwrapped.task_name == spec.task


def test_registering_twice_is_harmless():
    """register_karel_envs() may run again without warnings or changes."""
    import warnings

    from innatecoder.envs import register_karel_envs

    with warnings.catch_warnings():
        warnings.simplefilter("error")
        register_karel_envs()
