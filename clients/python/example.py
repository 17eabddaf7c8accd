#!/usr/bin/python3
"""Random hunters in a remote world: a minimal use of the auvhunt package.

Connects to a running ``auvhunt-world``, creates a world of the training
scenario with a batch of envs, steps them with random actions sampled from
its action space and prints every episode that ends (same-step auto-reset
starts the next one at once).

    auvhunt-world --listen 127.0.0.1:50051 &
    AUVHUNT_PYTHON_STUBS=build/python /usr/bin/python3 \\
        clients/python/example.py --steps 300

Its options and the settings it passes take the CLI's names (``--delay``
as ``auvhunt run --delay``).
"""

import argparse
import sys

from auvhunt import VectorEnv, WorldError


def parse_args(argv=None):
    """Command-line options."""
    parser = argparse.ArgumentParser(
        description="Run random hunters in an auvhunt-world and print the "
                    "episodes that end.")
    parser.add_argument("--address", default="127.0.0.1:50051",
                        help="host:port of auvhunt-world "
                             "(default: %(default)s)")
    parser.add_argument("--scenario", default="training",
                        help="shipped scenario (default: %(default)s)")
    parser.add_argument("--envs", type=int, default=4,
                        help="envs stepped together (default: %(default)s)")
    parser.add_argument("--steps", type=int, default=300,
                        help="batched steps to run (default: %(default)s)")
    parser.add_argument("--seed", type=int, default=0,
                        help="base seed: episode e uses seed + e "
                             "(default: %(default)s)")
    parser.add_argument("--delay", type=int, default=2,
                        help="acoustic latency L in steps, as auvhunt run "
                             "--delay (default: %(default)s)")
    return parser.parse_args(argv)


def main(argv=None):
    """Runs the example; returns the process exit status."""
    args = parse_args(argv)
    try:
        with VectorEnv(args.address, scenario=args.scenario, envs=args.envs,
                       seed=args.seed, delay=args.delay) as env:
            env.reset()
            env.action_space.seed(args.seed)
            print("world %s: %d envs x %d hunters, observation %s"
                  % (env.world_id, env.num_envs, env.num_hunters,
                     env.single_observation_space.shape))
            ended = 0
            for step in range(1, args.steps + 1):
                info = env.step(env.action_space.sample())[4]
                for episode in info["ended"]:
                    ended += 1
                    print("step %4d  env %d  episode %3d  %-18s steps %4d  "
                          "mean return %9.2f"
                          % (step, episode["env"], episode["episode"],
                             episode["outcome"], episode["steps"],
                             episode["mean_return"]))
            print("%d episodes ended in %d steps" % (ended, args.steps))
    except WorldError as error:
        print("example.py: %s" % error, file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
