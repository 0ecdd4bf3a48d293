#!/usr/bin/python3
"""Puts PNG frames side by side in one figure, each under its title, for the
frames in docs/ (docs/real-data.md says which command drew each frame).

  scripts/figure_grid.py --out docs/figures/F.png --columns 2 \
      "title one=a.png" "title two=b.png" ...

Needs python3-matplotlib.
"""
import argparse
import sys


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--out", required=True)
    ap.add_argument("--columns", type=int, default=2)
    ap.add_argument("--inches", type=float, default=3.0, help="width of one frame")
    ap.add_argument("frames", nargs="+", metavar="TITLE=PNG")
    a = ap.parse_args()
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.image as mpimg
        import matplotlib.pyplot as plt
    except ImportError:
        sys.exit("figure_grid: python3-matplotlib is not installed")
    items = []
    for f in a.frames:
        title, sep, path = f.rpartition("=")
        if not sep or not title:
            sys.exit(f"figure_grid: '{f}' is not TITLE=PNG")
        items.append((title, path))
    cols = min(a.columns, len(items))
    rows = (len(items) + cols - 1) // cols
    fig, axes = plt.subplots(rows, cols, figsize=(a.inches * cols, (a.inches + 0.4) * rows),
                             squeeze=False)
    for ax in axes.flat:
        ax.axis("off")
    for ax, (title, path) in zip(axes.flat, items):
        ax.imshow(mpimg.imread(path), interpolation="nearest")
        ax.set_title(title, fontsize=9)
    fig.tight_layout()
    fig.savefig(a.out, dpi=100)
    print(f"figure_grid: wrote {a.out}")


if __name__ == "__main__":
    main()
