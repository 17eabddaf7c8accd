#!/usr/bin/env python3
"""Writes the binary seed inputs of fuzz/corpus/{config,step}_fuzz from the
generated Python stubs (the layout seeds are JSON files):
    AUVHUNT_PYTHON_STUBS=build/python python3 fuzz/make_seeds.py
The first byte of each seed picks the message, as the harnesses read it."""
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "clients", "python"))
import auvhunt  # noqa: E402

pb, _ = auvhunt.load_stubs()
here = os.path.join(os.path.dirname(os.path.abspath(__file__)), "corpus")


def write(folder, name, kind, message):
    with open(os.path.join(here, folder, name), "wb") as f:
        f.write(bytes([kind]) + message.SerializeToString())


write("config_fuzz", "world_config", 0, pb.WorldConfig(
    num_envs=4, latency=2, update_period=1, warmup="hold", reward="team",
    seed=7, jitter=True, relative_bearing=True, max_steps=100,
    current_preset="shear", current_speed=0.3, keep_trajectories=2,
    loss_probability=0.1, extra_latency_max=2, team_potential=True,
    evader_velocity=True, ring_progress=True, layout_offset=3))
write("config_fuzz", "step_response", 1, pb.StepResponse(
    num_envs=1, num_hunters=2, observation_dim=3, observation=[0.5] * 6,
    reward=[1.0, 2.0], reward_terms=[0.0] * 12, terminated=[False],
    truncated=[False], outcome=[0], information_age=[0.0, 1.0], episode=[4]))
write("config_fuzz", "env_spec", 2, pb.EnvSpec(
    num_envs=2, num_hunters=6, max_steps=500, reward_terms=["capture"],
    observation=[pb.FieldSpec(name="x", low=-1.0, high=1.0)]))
write("step_fuzz", "step", 0, pb.StepRequest(actions=[0.1] * 18,
                                             want_global_state=True))
write("step_fuzz", "step_no_reset", 0, pb.StepRequest(actions=[-1.0] * 18,
                                                      no_auto_reset=True))
write("step_fuzz", "reset", 1, pb.ResetRequest(envs=[0], episodes=[5],
                                               want_global_state=True))
write("step_fuzz", "reset_all", 1, pb.ResetRequest())
write("step_fuzz", "trajectory", 2, pb.GetTrajectoryRequest(index=0))
write("step_fuzz", "spec", 3, pb.GetSpecRequest())
