"""A policy planned by evoi, rolled out in the gymnasium environment it came from.

FrozenLake 8 x 8 (slippery) becomes a Model with `evoi.from_gymnasium`: its transitions, its
start, the states that end an episode, its own reward, and its time limit as the horizon. The
optimal policy's exact value is its expected return; 1,000 seeded episodes in the environment
give a mean return within 3 standard errors of it.

    pip install 'evoi[gym]'
    python python/examples/gymnasium_rollout.py [--episodes N]
"""

import argparse
import math

import gymnasium as gym

import evoi


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--episodes", type=int, default=1000)
    episodes = parser.parse_args().episodes
    if episodes < 2:
        parser.error("--episodes: at least 2, for a standard error")

    env = gym.make("FrozenLake-v1", map_name="8x8")
    model = evoi.from_gymnasium(env)
    policy, value = model.solve()
    act = evoi.as_gymnasium_policy(policy, model)
    print(f"{model.name}: {model.num_states // (model.horizon + 1)} states, horizon {model.horizon}")
    print(f"exact value of the optimal policy: {value:.6f}")

    returns = []
    for episode in range(episodes):
        obs, _ = env.reset(seed=episode)
        total, t, done = 0.0, 0, False
        while not done:
            obs, reward, terminated, truncated, _ = env.step(act(obs, t))
            total += float(reward)
            t += 1
            done = terminated or truncated
        returns.append(total)
    mean = sum(returns) / episodes
    sd = math.sqrt(sum((r - mean) ** 2 for r in returns) / (episodes - 1))
    se = sd / math.sqrt(episodes)
    within = abs(mean - value) <= 3 * se
    print(f"mean return over {episodes} episodes: {mean:.6f} (standard error {se:.6f})")
    print(f"difference from the exact value: {(mean - value) / se:+.2f} standard errors ({'within' if within else 'outside'} 3)")


if __name__ == "__main__":
    main()
