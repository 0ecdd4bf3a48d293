#!/usr/bin/python3
"""PyTorch peer of budvln's policy (model/policy.h): the same architecture and
sizes (model.* defaults), timed the way bench/model/policy_bench.cc times ours:

  inference: one batched step for B envs (CNN, GRU step, attention, head)
             under no_grad; items = env steps
  training:  forward over a padded batch of B trajectories of T = 50 steps,
             backward from a given dloss/dlogits, AdamW step; items = steps
  train_frozen: the same with the CNN frozen and the 256-d frame features
             given (the fine-tuning configuration: actors ship features)

Prints one JSON object per measurement. Run with Debian's python3-torch:
  OPENBLAS_NUM_THREADS=1 /usr/bin/python3 bench/peers/torch_policy.py --threads 1
(bench/peers/run_model_peer.sh runs it next to the C++ benchmark.)
"""
import argparse
import json
import math
import time

import torch
import torch.nn as nn
import torch.nn.functional as F

# model.* defaults (model/model_config.h)
IMAGE = 64
CONV = [16, 32, 32, 32]
FEATURE = 256
VOCAB = 2504
EMBED = 64
INSTR_HIDDEN = 64
ACTION_EMBED = 32
STATE = 256
ATTN = 128
HEAD = 256
TOKENS = 30
T_TRAIN = 50


class Policy(nn.Module):
    def __init__(self):
        super().__init__()
        layers, cin, size = [], 3, IMAGE
        for c in CONV:
            layers += [nn.Conv2d(cin, c, 3, stride=2, padding=1), nn.ReLU()]
            cin, size = c, (size + 2 - 3) // 2 + 1
        self.cnn = nn.Sequential(*layers, nn.Flatten(), nn.Linear(cin * size * size, FEATURE),
                                 nn.ReLU())
        self.embed = nn.Embedding(VOCAB, EMBED)
        self.instr = nn.GRU(EMBED, INSTR_HIDDEN, bidirectional=True, batch_first=True)
        self.action_embed = nn.Embedding(5, ACTION_EMBED)
        self.gru = nn.GRU(FEATURE + ACTION_EMBED, STATE)
        self.q = nn.Linear(STATE, ATTN)
        self.k = nn.Linear(2 * INSTR_HIDDEN, ATTN)
        self.norm = nn.LayerNorm(STATE + 2 * INSTR_HIDDEN)
        self.fc1 = nn.Linear(STATE + 2 * INSTR_HIDDEN, HEAD)
        self.fc2 = nn.Linear(HEAD, 4)

    def encode_instruction(self, tokens, lengths):
        """tokens [B, L], lengths [B] -> values [B, L, 2Hi], keys [B, L, A], mask [B, L]."""
        packed = nn.utils.rnn.pack_padded_sequence(self.embed(tokens), lengths, batch_first=True,
                                                   enforce_sorted=False)
        out, _ = self.instr(packed)
        values, _ = nn.utils.rnn.pad_packed_sequence(out, batch_first=True,
                                                     total_length=tokens.shape[1])
        mask = torch.arange(tokens.shape[1])[None, :] < lengths[:, None]
        return values, self.k(values), mask

    def head(self, h, values, keys, mask):
        """h [..., B, S] -> logits [..., B, 4], attending over the instruction."""
        q = self.q(h)
        scores = torch.einsum('...ba,bla->...bl', q, keys) / math.sqrt(ATTN)
        scores = scores.masked_fill(~mask, float('-inf'))
        p = torch.softmax(scores, dim=-1)
        c = torch.einsum('...bl,bld->...bd', p, values)
        return self.fc2(F.relu(self.fc1(self.norm(torch.cat([h, c], dim=-1)))))

    def step(self, frames, prev_actions, h, instr):
        """One inference step for B envs: frames [B, 3, H, W], h [1, B, S]."""
        f = self.cnn(frames)
        x = torch.cat([f, self.action_embed(prev_actions)], dim=-1)
        out, h = self.gru(x[None], h)
        return self.head(out[0], *instr), h

    def forward(self, frames, prev_actions, tokens, lengths, features=None):
        """Training: frames [T, B, 3, H, W] (or features [T, B, F] with the CNN
        frozen), prev_actions [T, B] -> logits [T, B, 4]."""
        T, B = prev_actions.shape
        f = features
        if f is None:
            f = self.cnn(frames.reshape(T * B, *frames.shape[2:])).reshape(T, B, FEATURE)
        x = torch.cat([f, self.action_embed(prev_actions)], dim=-1)
        hs, _ = self.gru(x)
        return self.head(hs, *self.encode_instruction(tokens, lengths))


def timed(fn, min_time):
    """(wall seconds, process CPU seconds) per call, after a warm-up."""
    for _ in range(3):
        fn()
    n, start, cpu = 0, time.perf_counter(), time.process_time()
    while True:
        fn()
        n += 1
        elapsed = time.perf_counter() - start
        if elapsed >= min_time and n >= 3:
            return elapsed / n, (time.process_time() - cpu) / n


def report(bench, B, threads, items, sec):
    print(json.dumps({'peer': 'torch' if torch.backends.mkldnn.enabled else 'torch-no-mkldnn',
                      'bench': bench, 'B': B, 'threads': threads,
                      'items_per_second': items / sec[0],
                      'items_per_cpu_second': items / sec[1]}), flush=True)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument('--threads', type=int, default=1)
    ap.add_argument('--min-time', type=float, default=2.0)
    ap.add_argument('--inference-batches', default='1,8,32')
    ap.add_argument('--train-batches', default='8,32')
    ap.add_argument('--train-frozen-batches', default='8,32')
    ap.add_argument('--no-mkldnn', action='store_true',
                    help='PyTorch\'s own convolutions instead of oneDNN (faster here for 3->16)')
    args = ap.parse_args()
    torch.set_num_threads(args.threads)
    torch.backends.mkldnn.enabled = not args.no_mkldnn
    torch.manual_seed(0)
    model = Policy()
    tokens_per = torch.randint(1, VOCAB, (32, TOKENS))

    for B in [int(b) for b in args.inference_batches.split(',') if b]:
        frames = torch.rand(B, 3, IMAGE, IMAGE)
        prev = torch.ones(B, dtype=torch.long)
        with torch.no_grad():
            instr = model.encode_instruction(tokens_per[:B], torch.full((B,), TOKENS))
            h = [torch.zeros(1, B, STATE)]

            def infer():
                logits, h[0] = model.step(frames, prev, h[0], instr)
                return logits

            sec = timed(infer, args.min_time)
        report('inference', B, args.threads, B, sec)

    opt = torch.optim.AdamW(model.parameters(), lr=3e-4, weight_decay=0.01)
    for B in [int(b) for b in args.train_batches.split(',') if b]:
        frames = torch.rand(T_TRAIN, B, 3, IMAGE, IMAGE)
        prev = torch.randint(0, 5, (T_TRAIN, B))
        lengths = torch.full((B,), TOKENS)
        dl = (torch.rand(T_TRAIN, B, 4) - 0.5) * 0.02

        def train():
            opt.zero_grad(set_to_none=True)
            logits = model(frames, prev, tokens_per[:B], lengths)
            logits.backward(dl)
            opt.step()

        sec = timed(train, args.min_time)
        report('train', B, args.threads, T_TRAIN * B, sec)

    for p in model.cnn.parameters():
        p.requires_grad_(False)
    opt = torch.optim.AdamW([p for p in model.parameters() if p.requires_grad], lr=3e-4,
                            weight_decay=0.01)
    for B in [int(b) for b in args.train_frozen_batches.split(',') if b]:
        features = torch.rand(T_TRAIN, B, FEATURE)
        prev = torch.randint(0, 5, (T_TRAIN, B))
        lengths = torch.full((B,), TOKENS)
        dl = (torch.rand(T_TRAIN, B, 4) - 0.5) * 0.02

        def train_frozen():
            opt.zero_grad(set_to_none=True)
            logits = model(None, prev, tokens_per[:B], lengths, features=features)
            logits.backward(dl)
            opt.step()

        sec = timed(train_frozen, args.min_time)
        report('train_frozen', B, args.threads, T_TRAIN * B, sec)


if __name__ == '__main__':
    main()
