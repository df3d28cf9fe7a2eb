#!/usr/bin/env python3
"""Synthesises the accompaniment of a bundled score as a WAV file (mono, 16-bit, 22050 Hz).

    python3 scripts/make-music.py scores/03-developpes.bmn OUT.wav

The music is made by the project itself, so there is no licence question: a bass note on
count 1 and a chord on the other counts of every bar (I IV V I in C, bar by bar), each a
plucked tone (a few harmonics under an exponential decay). Every note starts exactly where the
score's `music` statements put its count (engine/score/bmn-text.md §3.1: `music at T`, markers
`music bar N [count C] at T`, linear between them, the last segment's rate after the last one),
so the recording is aligned with the score by construction. Python 3 standard library only;
deterministic (the same score gives the same bytes).
"""
import array
import math
import re
import sys
import wave

RATE = 22050


def alignment(text):
    """(bpm, counts, bars, offset, [(beat, recording seconds)]) from the score's header."""
    bpm = float(re.search(r"^tempo\s+([0-9.]+)\s+bpm", text, re.M | re.I).group(1))
    meter = re.search(r"^meter\s+(\d+)\s*/\s*\d+", text, re.M | re.I)
    counts = int(meter.group(1)) if meter else 4
    bars = max(int(b) for b in re.findall(r"^bar\s+(\d+)", text, re.M))
    off = re.search(r"^music\s+at\s+([0-9.]+)", text, re.M | re.I)
    offset = float(off.group(1)) if off else 0.0
    points = [(0.0, offset)]
    for bar, count, t in re.findall(
            r"^music\s+bar\s+(\d+)(?:\s+count\s+([0-9.]+))?\s+at\s+([0-9.]+)", text, re.M | re.I):
        points.append(((int(bar) - 1) * counts + (float(count or 1) - 1), float(t)))
    return bpm, counts, bars, offset, points


def recording_time(beat, bpm, points):
    """The recording's time of a beat: the score's timing (engine/motion/timing.hpp)."""
    if len(points) == 1:
        return points[0][1] + beat * 60.0 / bpm
    i = 1
    while i < len(points) - 1 and points[i][0] < beat:
        i += 1
    (b0, t0), (b1, t1) = points[i - 1], points[i]
    return t0 + (beat - b0) * (t1 - t0) / (b1 - b0)


_tones = {}


def tone(freq, length):
    """A plucked tone's samples (cached: the piece has few distinct notes)."""
    key = (freq, length)
    if key not in _tones:
        samples = []
        for n in range(int(length * RATE)):
            t = n / RATE
            env = math.exp(-t * 5.0) * min(1.0, t * 400.0)  # 2.5 ms attack, then decay
            samples.append(env * sum(math.sin(2 * math.pi * freq * h * t) / h ** 1.5
                                     for h in (1, 2, 3, 4)))
        _tones[key] = samples
    return _tones[key]


def pluck(out, start, freq, length, level):
    first = int(round(start * RATE))
    for n, v in enumerate(tone(freq, length)[:max(0, len(out) - first)]):
        out[first + n] += level * v


def main(score_path, out_path):
    text = open(score_path, encoding="utf-8").read()
    bpm, counts, bars, offset, points = alignment(text)
    end = recording_time(bars * counts, bpm, points) + 2.0
    out = [0.0] * int(end * RATE)
    roots = [130.81, 174.61, 196.00, 130.81]  # C3 F3 G3 C3
    for bar in range(bars):
        root = roots[bar % 4]
        for c in range(counts):
            t = recording_time(bar * counts + c, bpm, points)
            if c == 0:
                pluck(out, t, root / 2, 1.2, 0.5)
            for ratio in (2.0, 2.52, 3.0):  # the triad an octave up
                pluck(out, t, root * ratio, 0.5, 0.12 if c else 0.18)
    peak = max(1e-9, max(abs(v) for v in out))
    with wave.open(out_path, "wb") as w:
        w.setnchannels(1)
        w.setsampwidth(2)
        w.setframerate(RATE)
        pcm = array.array("h", (int(v / peak * 0.8 * 32767) for v in out))
        if sys.byteorder == "big":
            pcm.byteswap()  # WAV is little-endian
        w.writeframes(pcm.tobytes())
    print(f"{out_path}: {end:.1f} s, bar 1 count 1 at {offset} s, {len(points) - 1} marker(s)")


if __name__ == "__main__":
    if len(sys.argv) != 3:
        sys.exit("usage: make-music.py SCORE.bmn OUT.wav")
    main(sys.argv[1], sys.argv[2])
