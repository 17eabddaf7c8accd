#!/usr/bin/python3
"""Trains a tiny policy with PyTorch against an auvhunt-world: REINFORCE.

Every iteration starts a fresh episode in each of ``--envs`` envs of the
``learn-chase`` scenario (two hunters, no obstacles), runs them to their
end with a Gaussian policy (one small network shared by the hunters, the
observation in, the action's mean out), and takes one Adam step on the
policy gradient with the hunters' discounted returns, standardised, as
their advantages. It prints one line per iteration:

    iteration 3/20  episodes 8  captures 1  mean return -12.345  loss 0.0123

Debian's python3-torch is enough:

    auvhunt-world --listen 127.0.0.1:50051 &
    python3 clients/python/examples/train_tiny.py --iterations 20

(with the auvhunt package installed, or ``clients/python`` on PYTHONPATH).
A few iterations only show that it runs. Over 200 iterations (half a minute)
the mean return climbs from about -60 to about +150, while captures stay
rare: the recipes that capture are ``auvhunt train``'s.
"""

import argparse
import math
import sys

import numpy as np
import torch

from auvhunt import VectorEnv, WorldError

GAMMA = 0.99


def parse_args(argv=None):
    """Command-line options."""
    parser = argparse.ArgumentParser(
        description="Train a tiny policy with REINFORCE against an "
                    "auvhunt-world.")
    parser.add_argument("--address", default="127.0.0.1:50051",
                        help="host:port of auvhunt-world (default: "
                             "%(default)s)")
    parser.add_argument("--scenario", default="learn-chase",
                        help="shipped scenario (default: %(default)s)")
    parser.add_argument("--iterations", type=int, default=20,
                        help="policy updates (default: %(default)s)")
    parser.add_argument("--envs", type=int, default=8,
                        help="episodes per iteration, stepped together "
                             "(default: %(default)s)")
    parser.add_argument("--hidden", type=int, default=32,
                        help="hidden units (default: %(default)s)")
    parser.add_argument("--lr", type=float, default=3e-3,
                        help="Adam learning rate (default: %(default)s)")
    parser.add_argument("--seed", type=int, default=1,
                        help="seed of the network and of the actions' "
                             "sampling (default: %(default)s)")
    args = parser.parse_args(argv)
    if args.iterations < 1 or args.envs < 1 or args.hidden < 1:
        parser.error("--iterations, --envs and --hidden must be positive")
    return args


class GaussianPolicy(torch.nn.Module):
    """A hunter's policy: mean = tanh(MLP(observation)), a learned
    log-std per action number."""

    def __init__(self, obs_dim, action_dim, hidden):
        super().__init__()
        self.mean = torch.nn.Sequential(
            torch.nn.Linear(obs_dim, hidden), torch.nn.Tanh(),
            torch.nn.Linear(hidden, action_dim), torch.nn.Tanh())
        self.log_std = torch.nn.Parameter(torch.full((action_dim,), -0.5))

    def distribution(self, obs):
        """The action distribution for observations [..., obs_dim]."""
        return torch.distributions.Normal(self.mean(obs), self.log_std.exp())


def rollout(env, policy):
    """One episode in every env: returns the observations [T, N, H, D],
    actions [T, N, H, 3], rewards [T, N, H], the mask of the steps that
    belong to each env's episode [T, N], and the episodes' summaries."""
    obs, _ = env.reset()
    running = np.ones(env.num_envs, dtype=bool)
    observations, actions, rewards, masks, ended = [], [], [], [], []
    low, high = env.single_action_space.low, env.single_action_space.high
    while running.any():
        with torch.no_grad():
            action = policy.distribution(torch.from_numpy(obs)).sample()
        action = action.numpy()
        next_obs, reward, terminated, truncated, info = env.step(
            np.clip(action, low, high))
        observations.append(obs)
        actions.append(action)
        rewards.append(reward)
        masks.append(running.copy())
        ended += [e for e in info["ended"] if running[e["env"]]]
        running &= ~(terminated | truncated)
        obs = next_obs
    return (np.stack(observations), np.stack(actions), np.stack(rewards),
            np.stack(masks), ended)


def discounted_returns(rewards, masks):
    """Returns-to-go [T, N, H] of each env's episode (0 after its end)."""
    returns = np.zeros_like(rewards)
    following = np.zeros(rewards.shape[1:], dtype=rewards.dtype)
    for t in range(len(rewards) - 1, -1, -1):
        following = (rewards[t] + GAMMA * following) * masks[t][:, None]
        returns[t] = following
    return returns


def update(policy, optimizer, batch):
    """One REINFORCE step; returns the loss."""
    observations, actions, rewards, masks, _ = batch
    returns = discounted_returns(rewards, masks)
    valid = np.broadcast_to(masks[:, :, None], returns.shape)
    advantage = (returns - returns[valid].mean()) / (returns[valid].std() + 1e-6)
    weight = torch.from_numpy((advantage * valid).astype(np.float32))
    log_prob = policy.distribution(torch.from_numpy(observations)).log_prob(
        torch.from_numpy(actions)).sum(-1)
    loss = -(log_prob * weight).sum() / float(valid.sum())
    optimizer.zero_grad()
    loss.backward()
    optimizer.step()
    return float(loss.item())


def main(argv=None):
    """Trains; returns the process exit status."""
    args = parse_args(argv)
    torch.manual_seed(args.seed)
    torch.set_num_threads(1)
    try:
        # The default seed: episodes of their own, none of the evaluation's.
        with VectorEnv(args.address, scenario=args.scenario,
                       envs=args.envs) as env:
            obs_dim = env.single_observation_space.shape[-1]
            action_dim = env.single_action_space.shape[-1]
            policy = GaussianPolicy(obs_dim, action_dim, args.hidden)
            optimizer = torch.optim.Adam(policy.parameters(), lr=args.lr)
            print("training on %s: %d envs x %d hunters, observation %d, "
                  "action %d" % (args.scenario, env.num_envs, env.num_hunters,
                                 obs_dim, action_dim), flush=True)
            for iteration in range(1, args.iterations + 1):
                batch = rollout(env, policy)
                loss = update(policy, optimizer, batch)
                ended = batch[4]
                captures = sum(e["outcome"] == "capture" for e in ended)
                mean_return = np.mean([e["mean_return"] for e in ended])
                print("iteration %d/%d  episodes %d  captures %d  mean return "
                      "%.3f  loss %.4f" % (iteration, args.iterations,
                                           len(ended), captures, mean_return,
                                           loss), flush=True)
                if not math.isfinite(loss):
                    print("train_tiny.py: the loss is not finite",
                          file=sys.stderr)
                    return 1
    except WorldError as error:
        print("train_tiny.py: %s" % error, file=sys.stderr)
        return 1
    print("trained %d iterations" % args.iterations)
    return 0


if __name__ == "__main__":
    sys.exit(main())
