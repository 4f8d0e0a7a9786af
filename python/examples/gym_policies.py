"""Drive a gymnasium environment with a random policy and with the adaptive controller.

    python python/examples/gym_policies.py [--env rapier_dlo/Reach-v0] [--episodes 3]

The adaptive policy reads the environment's controller view (``env.unwrapped.native``) and
uses a model trained on 5 minutes of the rope's open-loop data; the random policy samples the
action space. Prints each episode's return, length and outcome.
"""

import argparse

import gymnasium as gym

import rapier_dlo as rd


def run(env, policy, episodes, seed):
    for episode in range(episodes):
        obs, info = env.reset(seed=seed + episode)
        total, steps, done = 0.0, 0, False
        while not done:
            obs, reward, terminated, truncated, info = env.step(policy(obs))
            total += reward
            steps += 1
            done = terminated or truncated
        outcome = "reached" if info["is_success"] else info.get("failure", "time limit")
        print(f"  episode {episode}: return {total:8.2f}, {steps:4d} steps, {outcome}, "
              f"final error {1000 * info['error']:.1f} mm")


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--env", default="rapier_dlo/Reach-v0")
    parser.add_argument("--episodes", type=int, default=3)
    args = parser.parse_args()
    env = gym.make(args.env)

    print("random policy")
    run(env, lambda obs: env.action_space.sample(), args.episodes, seed=0)

    native = env.unwrapped.native
    scene = native.scene
    model, _ = rd.train(rd.collect(scene, 5.0), scene=scene)
    controller = rd.Controller.adaptive(model, scene=scene)

    def adaptive(obs):
        u = controller.command(native.controller_observation(), native.controller_goal())
        return env.unwrapped.to_action(u)  # m/s made the normalised action

    print("adaptive controller")
    run(env, adaptive, args.episodes, seed=0)


if __name__ == "__main__":
    main()
