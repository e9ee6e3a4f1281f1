"""Environments of innatecoder; importing this registers every ``Karel-<Task>-v0`` id.

Gymnasium 1.x loads no plugins, so ``gymnasium.make("Karel-Seeder-v0")`` finds the id
only after this import; without it the id "doesn't exist". Either import it, using
Gymnasium's idiom for an import made only for its registrations, or name the module in
the id (it is imported by ``make``; the form for subprocess vector-env workers):

>>> import gymnasium as gym
>>> import innatecoder.envs
>>> gym.register_envs(innatecoder.envs)
>>> gym.make("Karel-Seeder-v0").spec.id
'Karel-Seeder-v0'
>>> gym.make("innatecoder.envs:Karel-Seeder-v0").spec.id
'Karel-Seeder-v0'

MicroRTS lives in :mod:`innatecoder.envs.microrts` (imported on demand).
"""

from innatecoder.envs.registration import KAREL_ENVS, register_karel_envs

__all__ = ["KAREL_ENVS", "KAREL_IDS", "register_karel_envs"]

register_karel_envs()

#: Every registered Karel id, in table order.
KAREL_IDS: tuple[str, ...] = tuple(spec.env_id for spec in KAREL_ENVS)
