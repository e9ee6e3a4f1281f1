"""A researcher's own MicroRTS bot, written on the abstraction layer the rush bots use.

``TwoWorkerRanged`` keeps two harvesters, builds one barracks and sends Ranged units at the
nearest enemy. It subclasses ``AbstractionLayerAI``, so path finding, translation to
low-level orders, NONE(10) parking and decision-point skipping (periods of a stalemate
included: the layer's ``repeat_key`` covers every piece of its state) come for free.
The script plays it against every built-in deterministic bot, both sides, and prints
the results:

    python examples/microrts_custom_bot.py --map basesWorkers16x16A
"""

from __future__ import annotations

import argparse

from innatecoder.envs.microrts import GameState, load_map, make_bot, play_game
from innatecoder.envs.microrts.bots import AbstractionLayerAI
from innatecoder.envs.microrts.bots.abstraction import Census


class TwoWorkerRanged(AbstractionLayerAI):
    """Two harvesters, one barracks, then Ranged units against the nearest enemy."""

    name = "TwoWorkerRanged"

    def plan(self, player: int, state: GameState) -> None:
        """Set this cycle's abstract actions (called only when a unit may be idle)."""
        utt = state.utt
        bank = state.banks[player]
        census = Census(state, player)
        if census.n_workers < 2 and bank >= utt["Worker"].cost:
            for base in census.idle_bases:
                self.train(base, utt["Worker"])
        if bank >= utt["Ranged"].cost:
            for barracks in census.idle_barracks:
                self.train(barracks, utt["Ranged"])
        for fighter in census.idle_fighters:
            self.attack_nearest(fighter, census)
        free = list(census.workers)
        self.build_if_missing(census.n_barracks, "Barracks", free, [], bank, 0, state)
        for worker in free:
            if not self.harvest_nearest(worker, census):
                self.attack_nearest(worker, census)


def main() -> None:
    parser = argparse.ArgumentParser(
        description=__doc__.splitlines()[0],
        formatter_class=argparse.ArgumentDefaultsHelpFormatter,
    )
    parser.add_argument("--map", default="basesWorkers16x16A", help="map name or file")
    parser.add_argument(
        "--max-cycles", type=int, default=None, help="cycle limit (None: the map's)"
    )
    args = parser.parse_args()
    game_map = load_map(args.map)
    print(f"TwoWorkerRanged on {game_map.name}")
    print(f"{'opponent':<12} {'as player 0':>14} {'as player 1':>14}")
    for name in ("PassiveAI", "WorkerRush", "LightRush", "HeavyRush", "RangedRush"):
        cells = []
        for me in (0, 1):
            bots = [TwoWorkerRanged(), make_bot(name)]
            if me == 1:
                bots.reverse()
            state = GameState.from_map(game_map, max_cycles=args.max_cycles)
            r = play_game(state, bots[0], bots[1], skip=True)
            outcome = (
                "draw" if r.winner == -1 else ("win" if r.winner == me else "loss")
            )
            cells.append(f"{outcome} @{r.cycles}")
        print(f"{name:<12} {cells[0]:>14} {cells[1]:>14}")


if __name__ == "__main__":
    main()
