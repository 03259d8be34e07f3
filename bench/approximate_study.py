#!/usr/bin/python3
"""Summarises the small-team study of the approximate method and draws the mission figure.

The study (docs/benchmarks.md "Small teams"), two shards side by side:
  HEDGE_STUDY_FIRST=0 HEDGE_STUDY_END=100 HEDGE_STUDY_CSV=s0.csv \
    nice -n 10 build/tests/approximate_test -tc='study*' --no-skip &
  HEDGE_STUDY_FIRST=100 HEDGE_STUDY_END=200 HEDGE_STUDY_CSV=s1.csv \
    nice -n 10 build/tests/approximate_test -tc='study*' --no-skip
  /usr/bin/python3 bench/approximate_study.py --study s0.csv s1.csv
(HEDGE_STUDY_EXACT=docs/approximate_study.csv takes the exact values from the committed rows
where the sizes match: a change to the approximate method is then measured in minutes. The
early_finishes column says whether the approximate plan has early finishes.)

The README's figure (docs/mission_growth.png) from build/bench/team_growth's CSV:
  /usr/bin/python3 bench/approximate_study.py --growth team_growth.csv \
    --figure docs/mission_growth.png

The loss of a mission is (exact - approximate) / |exact| (0 when both are 0).
"""
import argparse
import csv
import statistics


def loss(exact, value):
    if exact == value:
        return 0.0
    return (exact - value) / max(abs(exact), 1e-9)


def describe(rows, label):
    losses = sorted(loss(r["exact"], r["approximate"]) for r in rows)
    if not losses:
        return
    below = sum(r["approximate"] < r["reactive"] - 1e-9 * (1 + abs(r["reactive"])) for r in rows)
    at = lambda q: losses[int(q * (len(losses) - 1))]
    print(f"{label}: {len(losses)} missions, loss mean {100 * statistics.fmean(losses):.4f}% "
          f"median {100 * at(0.5):.4f}% p90 {100 * at(0.9):.4f}% worst {100 * losses[-1]:.4f}% "
          f"best {100 * losses[0]:.4f}%; over 1%: {sum(l > 0.01 for l in losses)}, "
          f"over 3%: {sum(l > 0.03 for l in losses)}; below reactive: {below}")


def study(paths):
    rows = []
    for path in paths:
        with open(path) as f:
            for r in csv.DictReader(f):
                rows.append({k: float(v) for k, v in r.items()})
    rows.sort(key=lambda r: r["serial"])
    describe(rows, "all")
    describe([r for r in rows if r["within_reach"]], "  within reach (every 3rd)")
    describe([r for r in rows if not r["within_reach"]], "  out of reach")
    describe([r for r in rows if r["robots_may_idle"]], "  robots_may_idle")
    describe([r for r in rows if r["early_finishes"]], "  early finishes in the approximate plan")
    describe([r for r in rows if r["robots"] > r["destinations"]], "  more robots than destinations")
    for n in range(2, 7):
        describe([r for r in rows if r["robots"] == n], f"  n={n}")
    for k in range(1, 4):
        describe([r for r in rows if r["checkpoints"] == k], f"  k={k}")
    seconds = lambda key: sum(r[key] for r in rows)
    print(f"seconds (one thread): exact {seconds('exact_seconds'):.1f}, "
          f"approximate plan {seconds('approximate_seconds'):.1f}")
    worst = sorted(rows, key=lambda r: -loss(r["exact"], r["approximate"]))[:5]
    for r in worst:
        print(f"  worst: serial {int(r['serial'])} n={int(r['robots'])} m={int(r['destinations'])} "
              f"k={int(r['checkpoints'])} idle={int(r['robots_may_idle'])} "
              f"exact {r['exact']:.6f} approximate {r['approximate']:.6f} "
              f"reactive {r['reactive']:.6f} loss {100 * loss(r['exact'], r['approximate']):.3f}%")


def growth(path, figure):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    series = {}
    bounds = {}
    with open(path) as f:
        for r in csv.DictReader(f):
            n = int(r["robots"])
            value, se, bound = float(r["expected_reward"]), float(r["standard_error"]), float(r["bound"])
            bounds[n] = bound
            series.setdefault(r["policy"], []).append((n, 100 * (bound - value) / bound, 100 * se / bound))
    style = {"exact": ("k", "s", "exact plan"),
             "approximate": ("tab:blue", "o", "approximate"),
             "reactive": ("tab:orange", "^", "reactive"),
             "fixed": ("tab:red", "v", "fixed")}
    fig, ax = plt.subplots(figsize=(7.5, 4.2), dpi=110)
    for name in ("fixed", "reactive", "approximate", "exact"):
        if name not in series:
            continue
        color, marker, label = style[name]
        points = sorted(series[name])
        ax.errorbar([p[0] for p in points], [p[1] for p in points],
                    yerr=[2 * p[2] for p in points], color=color, marker=marker, label=label,
                    capsize=2, linewidth=1.2, markersize=5)
    top = ax.get_ylim()[1] * 1.25
    ax.set_ylim(top=top)
    small = max(n for n, _, _ in series.get("exact", [(0, 0, 0)]))
    if small:
        ax.axvspan(1.5, small + 0.5, color="0.93", zorder=0)
        ax.text(1.6, top * 0.97, "exact evaluation", va="top", fontsize=8, color="0.35")
        ax.text(small + 0.7, top * 0.97, "online Monte Carlo (+-2 se)", va="top",
                fontsize=8, color="0.35")
    ax.set_xscale("log")
    ticks = sorted(bounds)
    ax.set_xticks(ticks)
    ax.set_xticklabels([str(t) for t in ticks])
    ax.minorticks_off()
    ax.set_xlabel("robots (field trial, 3 checkpoints)")
    ax.set_ylabel("gap to the clairvoyant bound (% of the bound)")
    ax.set_title("Expected reward against the bound as the team grows (one mission per size)")
    ax.grid(True, alpha=0.3)
    ax.legend(loc="upper center", bbox_to_anchor=(0.5, 0.91), ncol=4, fontsize=8)
    fig.tight_layout()
    fig.savefig(figure)
    print(f"wrote {figure}")


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--study", nargs="+", help="the study's CSV shards")
    parser.add_argument("--growth", help="build/bench/team_growth's CSV")
    parser.add_argument("--figure", default="docs/mission_growth.png")
    args = parser.parse_args()
    if args.study:
        study(args.study)
    if args.growth:
        growth(args.growth, args.figure)
    if not args.study and not args.growth:
        parser.error("give --study or --growth")


if __name__ == "__main__":
    main()
