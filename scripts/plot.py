#!/usr/bin/python3
"""Draws the figures of one exoctl NDJSON recording as PNG files.

  <stem>-panel.png   angle, window indices, weights and output level over time, per arm
                     (the H-PULSE paper's Fig. 2(b))
  <stem>-levels.png  box plot of the per-trial median level per task (Fig. 4)
  <stem>-effort.png  simulated effort RMS per condition and task, flexor up and
                     extensor down (the simulated counterpart of the papers' EMG bars)

<stem> is the recording's file name without its extension; the files go beside the
recording unless --out names a folder. A figure the recording holds no data for is
skipped with a note on stderr. Exit codes: 0 done, 64 bad arguments, 65 malformed
recording (FILE:LINE: message), 66 recording missing or unreadable, 69 matplotlib
missing (install python3-matplotlib), 74 a figure could not be written.

The per-trial statistics follow `exoctl report`: a trial is the stretch between a
trial_start event and its trial_end; its level is the median of the algorithm's
window levels in it (the sample levels where it has no window); the effort RMS is
sqrt(sum(max(e, 0)^2) / n) for the flexor and sqrt(sum(min(e, 0)^2) / n) for the
extensor over the n samples with an effort. The effort is a simulated model, not EMG.
"""

import argparse
import json
import math
import os
import sys

EXIT_USAGE = 64
EXIT_DATAERR = 65
EXIT_NOINPUT = 66
EXIT_UNAVAILABLE = 69
EXIT_IOERR = 74

ARMS = ("left", "right")
# The task library's names in the order the figures list them; others follow in order
# of first appearance.
TASK_ORDER = ("A", "B", "C", "D", "E", "F", "rom", "isometric", "dynamic", "carrying",
              "bending", "stand", "rest")
# Most points kept per plotted sample series; longer recordings are decimated.
DEFAULT_MAX_POINTS = 4000
# Window record members the panel draws, with their legend names.
INDEX_FIELDS = (("x_stat", "x_stat"), ("x_dyn", "x_dyn"))
WEIGHT_FIELDS = (("w_stat", "w_stat"), ("w_dyn", "w_dyn"))


class DataError(Exception):
    """A malformed line: the message without FILE:LINE."""


def is_number(value):
    return isinstance(value, (int, float)) and not isinstance(value, bool)


def optional_number(record, key, name):
    """record[key] as a float, None when absent or null; DataError for another type."""
    value = record.get(key)
    if value is None:
        return None
    if not is_number(value):
        raise DataError(f"{name} is not a number")
    return float(value)


class Decimated:
    """Keeps at most about max_points evenly spaced points of a stream."""

    def __init__(self, max_points):
        self.max_points = max(2, max_points)
        self.stride = 1
        self.count = 0
        self.points = []

    def add(self, point):
        if self.count % self.stride == 0:
            self.points.append(point)
            if len(self.points) >= 2 * self.max_points:
                self.points = self.points[::2]
                self.stride *= 2
        self.count += 1


class TrialArm:
    def __init__(self):
        self.window_levels = []
        self.sample_levels = []
        self.flexor_sq = 0.0
        self.extensor_sq = 0.0
        self.effort_n = 0


class Trial:
    def __init__(self, record):
        self.index = record["trial"]
        self.subject = record["subject"]
        self.condition = record["condition"]
        self.task = record["task"]
        self.arms = {arm: TrialArm() for arm in ARMS}

    def level(self, arm):
        a = self.arms[arm]
        levels = a.window_levels or a.sample_levels
        return median(levels) if levels else None

    def effort(self, arm):
        a = self.arms[arm]
        if a.effort_n == 0:
            return None
        return math.sqrt(a.flexor_sq / a.effort_n), math.sqrt(a.extensor_sq / a.effort_n)


def median(values):
    s = sorted(values)
    n = len(s)
    mid = n // 2
    return s[mid] if n % 2 else 0.5 * (s[mid - 1] + s[mid])


def trial_members(record, event):
    trial = record.get("trial")
    if not is_number(trial):
        raise DataError(f"{event} 'trial' is missing or not a number")
    for key in ("task", "subject", "condition"):
        if not isinstance(record.get(key), str):
            raise DataError(f"{event} '{key}' is not a string")


class Recording:
    """What the figures need from one recording, read line by line."""

    def __init__(self, max_points):
        self.samples = {arm: Decimated(max_points) for arm in ARMS}  # (t, angle, level)
        self.windows = {arm: [] for arm in ARMS}
        self.trials = []  # closed trials
        self.spans = []  # (t_start, t_end, task) of closed trials
        self.open = None
        self.open_t = 0.0
        self.angle_name = "theta_deg"

    def read(self, path):
        with open(path, "r", encoding="utf-8", errors="strict") as stream:
            line_number = 0
            try:
                for line_number, line in enumerate(stream, 1):
                    if line.strip():
                        self.record(line)
            except DataError as error:
                raise DataError(f"{path}:{line_number}: {error}") from None
            except UnicodeDecodeError as error:
                raise DataError(f"{path}:{line_number + 1}: not UTF-8 ({error.reason})") from None
        self.open = None  # an unfinished trial is left out

    def record(self, line):
        try:
            record = json.loads(line)
        except json.JSONDecodeError as error:
            raise DataError(f"invalid JSON at column {error.colno}: {error.msg}") from None
        if not isinstance(record, dict):
            raise DataError("not a JSON object")
        kind = record.get("type")
        if not isinstance(kind, str):
            raise DataError("record without a string 'type'")
        if kind == "sample":
            self.sample(record)
        elif kind == "window":
            self.window(record)
        elif kind == "event":
            self.event(record)

    def sample(self, record):
        t = record.get("t")
        if not is_number(t):
            raise DataError("sample 't' is missing or not a number")
        for arm in ARMS:
            values = record.get(arm)
            if not isinstance(values, dict):
                continue
            name = f"sample '{arm}."
            if "theta_deg" not in values and "q_deg" in values:
                self.angle_name = "q_deg"
            angle = optional_number(values, self.angle_name, name + self.angle_name + "'")
            level = optional_number(values, "level", name + "level'")
            if level is None:
                level = optional_number(values, "level_cmd", name + "level_cmd'")
            effort = optional_number(values, "effort_Nm", name + "effort_Nm'")
            self.samples[arm].add((float(t), angle, level))
            if self.open is None:
                continue
            a = self.open.arms[arm]
            if not a.window_levels and level is not None and level >= 0 and "level" in values:
                a.sample_levels.append(level)
            if effort is not None:
                if effort > 0:
                    a.flexor_sq += effort * effort
                else:
                    a.extensor_sq += effort * effort
                a.effort_n += 1

    def window(self, record):
        arm = record.get("arm")
        if arm not in ARMS:
            raise DataError("window 'arm' is not \"left\" or \"right\"")
        level = record.get("level")
        if not is_number(level):
            raise DataError("window 'level' is missing or not a number")
        t = record.get("t")
        if not is_number(t):
            raise DataError("window 't' is missing or not a number")
        values = {"t": float(t), "level": float(level)}
        for key, _ in INDEX_FIELDS + WEIGHT_FIELDS + (("A", "A"),):
            values[key] = optional_number(record, key, f"window '{key}'")
        self.windows[arm].append(values)
        if self.open is not None:
            a = self.open.arms[arm]
            a.window_levels.append(float(level))
            a.sample_levels = []

    def event(self, record):
        event = record.get("event")
        t = record.get("t")
        t = float(t) if is_number(t) else 0.0
        if event == "trial_start":
            trial_members(record, event)
            if self.open is not None:
                raise DataError(f"trial_start of trial {record['trial']} while trial "
                                f"{self.open.index} is open")
            self.open = Trial(record)
            self.open_t = t
        elif event == "trial_end":
            trial_members(record, event)
            if self.open is None:
                raise DataError(f"trial_end of trial {record['trial']} without its trial_start")
            if record["trial"] != self.open.index:
                raise DataError(f"trial_end of trial {record['trial']} while trial "
                                f"{self.open.index} is open")
            self.trials.append(self.open)
            self.spans.append((self.open_t, t, self.open.task))
            self.open = None
        elif event == "protocol" and record.get("state") in ("abort", "interrupt"):
            self.open = None


def ordered_tasks(trials):
    names = list(TASK_ORDER)
    for trial in trials:
        if trial.task not in names:
            names.append(trial.task)
    return [name for name in names if any(t.task == name for t in trials)]


def ordered_conditions(trials):
    names = []
    for trial in trials:
        if trial.condition not in names:
            names.append(trial.condition)
    return names


def draw_panel(plt, rec, title):
    has_samples = any(rec.samples[arm].points for arm in ARMS)
    has_windows = any(rec.windows[arm] for arm in ARMS)
    if not has_samples and not has_windows:
        return None
    fig, axes = plt.subplots(4, 1, sharex=True, figsize=(11, 9))
    styles = {"left": "-", "right": "--"}
    for arm in ARMS:
        points = [p for p in rec.samples[arm].points if p[1] is not None]
        if points:
            axes[0].plot([p[0] for p in points], [p[1] for p in points], styles[arm],
                         linewidth=0.8, label=f"{arm}")
        windows = rec.windows[arm]
        for axis, fields in ((axes[1], INDEX_FIELDS), (axes[2], WEIGHT_FIELDS)):
            for key, name in fields:
                w = [x for x in windows if x[key] is not None]
                if w:
                    axis.step([x["t"] for x in w], [x[key] for x in w], styles[arm], where="post",
                              marker=".", linewidth=0.9, label=f"{name} {arm}")
        if windows:
            axes[3].step([x["t"] for x in windows], [x["level"] for x in windows], styles[arm],
                         where="post", marker="o", markersize=3, linewidth=1.2,
                         label=f"window level {arm}")
        levels = [p for p in rec.samples[arm].points if p[2] is not None]
        if levels:
            axes[3].plot([p[0] for p in levels], [p[2] for p in levels], styles[arm], alpha=0.5,
                         linewidth=0.8, label=f"sample level {arm}")
    for start, end, task in rec.spans:
        for axis in axes:
            axis.axvspan(start, end, color="0.92", zorder=0)
            axis.axvline(start, color="0.6", linewidth=0.5, zorder=0)
        axes[0].annotate(task, ((start + end) / 2, 1.0), xycoords=("data", "axes fraction"),
                         ha="center", va="bottom", fontsize=8)
    axes[0].set_ylabel(f"angle ({rec.angle_name})")
    axes[1].set_ylabel("indices (level)")
    axes[2].set_ylabel("weights")
    axes[2].set_ylim(-0.05, 1.05)
    axes[3].set_ylabel("output level")
    axes[3].set_xlabel("t (s)")
    for axis in axes:
        axis.grid(True, linewidth=0.3)
        if axis.get_legend_handles_labels()[0]:
            axis.legend(loc="upper right", fontsize=7, ncol=4)
    fig.suptitle(f"{title}: angle, window indices, weights and output level")
    fig.tight_layout()
    return fig


def draw_levels(plt, rec, title):
    tasks = [task for task in ordered_tasks(rec.trials)
             if any(t.level(arm) is not None for t in rec.trials if t.task == task
                    for arm in ARMS)]
    if not tasks:
        return None
    data = [[t.level(arm) for t in rec.trials if t.task == task for arm in ARMS
             if t.level(arm) is not None] for task in tasks]
    fig, axis = plt.subplots(figsize=(1.2 * len(tasks) + 3, 4.5))
    axis.boxplot(data, labels=tasks, whis=1.5)
    axis.set_xlabel("task")
    axis.set_ylabel("per-trial median level (both arms)")
    axis.set_ylim(-0.5, max(6.5, max(max(d) for d in data) + 0.5))
    axis.grid(True, axis="y", linewidth=0.3)
    counts = ", ".join(f"{task}: {len(d)}" for task, d in zip(tasks, data))
    axis.set_title(f"{title}: level per task (n = {counts})", fontsize=9)
    fig.tight_layout()
    return fig


def draw_effort(plt, rec, title):
    trials = [t for t in rec.trials if any(t.effort(arm) for arm in ARMS)]
    if not trials:
        return None
    tasks = ordered_tasks(trials)
    conditions = ordered_conditions(trials)
    fig, axis = plt.subplots(figsize=(max(6, 1.8 * len(tasks) * max(1, len(conditions)) / 2), 4.8))
    width = 0.8 / len(conditions)
    colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    for c, condition in enumerate(conditions):
        flexor, extensor, xs = [], [], []
        for k, task in enumerate(tasks):
            values = [t.effort(arm) for t in trials if t.task == task and t.condition == condition
                      for arm in ARMS if t.effort(arm)]
            if not values:
                continue
            xs.append(k - 0.4 + width * (c + 0.5))
            flexor.append(sum(v[0] for v in values) / len(values))
            extensor.append(sum(v[1] for v in values) / len(values))
        colour = colours[c % len(colours)]
        axis.bar(xs, flexor, width, color=colour, label=f"{condition}")
        axis.bar(xs, [-e for e in extensor], width, color=colour, alpha=0.45)
    axis.axhline(0, color="black", linewidth=0.6)
    axis.set_xticks(range(len(tasks)))
    axis.set_xticklabels(tasks)
    axis.set_xlabel("task")
    axis.set_ylabel("effort RMS (N·m): flexor up, extensor down")
    axis.grid(True, axis="y", linewidth=0.3)
    axis.legend(fontsize=8)
    axis.set_title(f"{title}: simulated shoulder effort per condition and task "
                   "(a model, not EMG)", fontsize=9)
    fig.tight_layout()
    return fig


def main(argv):
    parser = argparse.ArgumentParser(
        description="Draw the panel, level box plot and effort bars of an exoctl NDJSON "
                    "recording as PNG files named after it.")
    parser.add_argument("recording", help="NDJSON recording (telemetry file stream)")
    parser.add_argument("--out", help="folder for the PNG files (default: beside the recording)")
    parser.add_argument("--max-points", type=int, default=DEFAULT_MAX_POINTS,
                        help="most points per plotted sample series (default: %(default)s)")
    try:
        args = parser.parse_args(argv)
    except SystemExit as exit_:
        return 0 if exit_.code == 0 else EXIT_USAGE

    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError as error:
        print(f"plot.py: matplotlib is missing ({error}): install python3-matplotlib",
              file=sys.stderr)
        return EXIT_UNAVAILABLE

    rec = Recording(args.max_points)
    try:
        rec.read(args.recording)
    except DataError as error:
        print(error, file=sys.stderr)
        return EXIT_DATAERR
    except OSError as error:
        print(f"{args.recording}: cannot open: {error.strerror}", file=sys.stderr)
        return EXIT_NOINPUT

    out_dir = args.out or os.path.dirname(os.path.abspath(args.recording))
    try:
        os.makedirs(out_dir, exist_ok=True)
    except OSError as error:
        print(f"{out_dir}: cannot create: {error.strerror}", file=sys.stderr)
        return EXIT_IOERR
    stem = os.path.splitext(os.path.basename(args.recording))[0]
    figures = (("panel", draw_panel, "no sample or window records"),
               ("levels", draw_levels, "no trial with a level"),
               ("effort", draw_effort, "no trial with effort samples"))
    for name, draw, missing in figures:
        fig = draw(plt, rec, stem)
        if fig is None:
            print(f"plot.py: {args.recording}: {missing}: {stem}-{name}.png skipped",
                  file=sys.stderr)
            continue
        path = os.path.join(out_dir, f"{stem}-{name}.png")
        try:
            fig.savefig(path, dpi=100, metadata={"Software": None})
        except OSError as error:
            print(f"{path}: cannot write: {error.strerror}", file=sys.stderr)
            return EXIT_IOERR
        finally:
            plt.close(fig)
        print(path)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
