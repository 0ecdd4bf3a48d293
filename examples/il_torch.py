#!/usr/bin/python3
"""Imitation learning with PyTorch on budvln's VecEnv: a small recurrent
policy (CNN over RGB-D frames, GRU over the instruction, GRU over time)
trained by cross-entropy on the oracle's actions while the environments
execute them (teacher forcing, as VLN-CE's IL baseline), then evaluated
greedily on an unseen split.

    ./build/release/budvln train --config configs/quickstart.yaml   # makes data/quickstart
    PYTHONPATH=build/release/python python3 examples/il_torch.py

Everything is on the CPU. --updates, --envs and --eval-episodes size the run;
the defaults take a few minutes on 2 cores.
"""
import argparse
import time

import numpy as np
import torch
import torch.nn as nn
import torch.nn.functional as F

import budvln

START = 4  # the "previous action" of a first step


class Policy(nn.Module):
    def __init__(self, vocab, hidden=128):
        super().__init__()
        self.cnn = nn.Sequential(
            nn.Conv2d(4, 16, 5, stride=2, padding=2), nn.ReLU(),
            nn.Conv2d(16, 32, 3, stride=2, padding=1), nn.ReLU(),
            nn.Conv2d(32, 32, 3, stride=2, padding=1), nn.ReLU(),
            nn.AdaptiveAvgPool2d(4), nn.Flatten(), nn.Linear(32 * 16, hidden), nn.ReLU())
        self.embed = nn.Embedding(vocab, 32, padding_idx=0)
        self.instruction = nn.GRU(32, hidden, batch_first=True)
        self.previous = nn.Embedding(5, 16)
        self.state = nn.GRUCell(2 * hidden + 16, hidden)
        self.head = nn.Linear(hidden, 4)
        self.hidden = hidden

    def encode(self, tokens):
        """The instruction's last GRU state, per env: [N, hidden]."""
        lengths = (tokens != 0).sum(1).clamp(min=1)
        packed = nn.utils.rnn.pack_padded_sequence(self.embed(tokens), lengths.cpu(),
                                                   batch_first=True, enforce_sorted=False)
        return self.instruction(packed)[1][0]

    def forward(self, frames, instruction, previous, h):
        x = torch.cat([self.cnn(frames), instruction, self.previous(previous)], dim=1)
        h = self.state(x, h)
        return self.head(h), h


def frames_of(obs):
    """RGB in [0, 1] and depth over its 10 m range, as [N, 4, H, W]."""
    rgb = torch.from_numpy(obs["rgb"].copy()).float().div_(255).permute(0, 3, 1, 2)
    depth = torch.from_numpy(obs["depth"].copy()).div_(10).unsqueeze(1)
    return torch.cat([rgb, depth], dim=1)


def tokens_of(obs):
    return torch.from_numpy(obs["instruction_tokens"].astype(np.int64))


def train(policy, env, updates, steps_per_update, lr):
    opt = torch.optim.Adam(policy.parameters(), lr=lr)
    obs = env.reset()
    n = env.num_envs
    h = torch.zeros(n, policy.hidden)
    previous = torch.full((n,), START, dtype=torch.long)
    for update in range(1, updates + 1):
        loss = 0.0
        for _ in range(steps_per_update):
            expert = torch.from_numpy(obs["oracle_action"].astype(np.int64))
            logits, h = policy(frames_of(obs), policy.encode(tokens_of(obs)), previous, h)
            loss = loss + F.cross_entropy(logits, expert)
            obs, _, done, _ = env.step(expert.numpy())
            ended = torch.from_numpy(done.copy())
            previous = torch.where(ended, torch.full_like(expert, START), expert)
            h = h * (~ended).float().unsqueeze(1)
        opt.zero_grad()
        (loss / steps_per_update).backward()
        opt.step()
        h = h.detach()
        if update % max(1, updates // 10) == 0 or update == updates:
            print(f"update {update}/{updates}  loss {loss.item() / steps_per_update:.3f}",
                  flush=True)


@torch.no_grad()
def evaluate(policy, env, episodes, max_steps):
    obs = env.reset()
    n = env.num_envs
    h = torch.zeros(n, policy.hidden)
    previous = torch.full((n,), START, dtype=torch.long)
    finished = []
    for _ in range(max_steps):
        logits, h = policy(frames_of(obs), policy.encode(tokens_of(obs)), previous, h)
        action = logits.argmax(1)
        obs, _, done, info = env.step(action.numpy())
        ended = torch.from_numpy(done.copy())
        finished += [i for d, i in zip(done, info) if d]
        previous = torch.where(ended, torch.full_like(action, START), action)
        h = h * (~ended).float().unsqueeze(1)
        if len(finished) >= episodes:
            break
    return finished[:episodes]


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--data", default="data/quickstart")
    ap.add_argument("--train-split", default="train")
    ap.add_argument("--eval-split", default="val_unseen")
    ap.add_argument("--envs", type=int, default=8)
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--updates", type=int, default=300)
    ap.add_argument("--steps-per-update", type=int, default=16)
    ap.add_argument("--lr", type=float, default=1e-3)
    ap.add_argument("--eval-episodes", type=int, default=50)
    ap.add_argument("--seed", type=int, default=0)
    a = ap.parse_args()
    torch.manual_seed(a.seed)
    torch.set_num_threads(max(1, a.threads))
    vocab = 1 + max(max(e["instruction_tokens"], default=0)
                    for split in (a.train_split, a.eval_split)
                    for e in budvln.read_dataset(a.data, split))
    policy = Policy(vocab)
    started = time.time()
    train(policy, budvln.VecEnv(a.data, a.train_split, num_envs=a.envs, threads=a.threads,
                                seed=a.seed), a.updates, a.steps_per_update, a.lr)
    env = budvln.VecEnv(a.data, a.eval_split, num_envs=a.envs, threads=a.threads, seed=a.seed,
                        oracle_actions=False)
    finished = evaluate(policy, env, a.eval_episodes, max_steps=100000)
    if not finished:
        raise SystemExit("no evaluation episode ended")
    mean = {k: float(np.mean([i[k] for i in finished])) for k in ("ne", "sr", "spl", "ndtw")}
    print(f"{a.eval_split}, {len(finished)} episodes: NE {mean['ne']:.2f}  SR {100 * mean['sr']:.1f}"
          f"  SPL {100 * mean['spl']:.1f}  nDTW {100 * mean['ndtw']:.1f}"
          f"  ({time.time() - started:.0f} s)")


if __name__ == "__main__":
    main()
