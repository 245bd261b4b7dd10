"""The teleop page's frame rate and per-frame draw time, in headless Chromium (results: docs/BENCHMARKS.md).

    python benchmarks/bench_teleop_page.py [--task stack] [--seconds 5] [--repeats 3] [--width 1280 --height 720]

The project's own server streams a live recording session (the arm driven
round a circle by scripted controller messages, as a hand would) to the page,
which draws the model's geoms as it does for the operator. Chromium's
headless frame clock is locked to 60 Hz, so it runs with that lock lifted
(``UNLOCKED_FRAME_RATE``): then every frame still goes through the whole
pipeline, and the frame rate is what the page and the renderer can do. WebGL
is SwiftShader, on the CPU.

For no view (frames that only clear: the pipeline's own floor), one view per
frame (the window) and two (a headset's two eyes, side by side in the window,
as the immersive loop draws each XRView), it reports:
- frames/s: frames shown in ``--seconds`` of the page's clock, median of the repeats;
- draw time per frame, median and 95th percentile over every timed frame of
  the repeats: the page's drawing (``drawFrame`` per view) until a one-pixel
  ``readPixels`` returns, i.e. with the renderer's work done; and the
  JavaScript part alone (until the draw calls are issued).
The variants take turns within each repeat, so load that drifts hits all alike.
The headset's budget is 11.1 ms a frame at 90 Hz, 13.9 ms at 72 Hz.
"""

from __future__ import annotations

import argparse
import math
import os
import statistics
import threading
import time

from torchrl_demoaug.teleop import DemoRecorder, Mapping, TeleopMessage
from torchrl_demoaug.teleop.headless import HeadlessChromium
from torchrl_demoaug.teleop.webxr import WebXRServer

UNLOCKED_FRAME_RATE = ("--disable-frame-rate-limit", "--disable-gpu-vsync", "--run-all-compositor-stages-before-draw")
HEADSET_RATES_HZ = (72, 90)
VIEWS = (0, 1, 2)  # views drawn per frame: none (clear only), the window's one, a headset's two

# Wraps the page's drawFrame (a global of app.js): draws each of `views` side by side, counts frames, and
# optionally waits for the renderer (gl.finish) to time the whole frame.
INSTRUMENT = """
(() => {
  const original = drawFrame;
  window.bench = { views: 1, finish: false, frames: 0, times: [] };
  const pixel = new Uint8Array(4);
  drawFrame = (projection, view) => {
    const start = performance.now(), width = gl.drawingBufferWidth / bench.views;
    for (let v = 0; v < bench.views; v++) {
      if (bench.views > 1) gl.viewport(v * width, 0, width, gl.drawingBufferHeight);
      original(projection, view);
    }
    const issued = performance.now();
    if (bench.finish) {
      gl.readPixels(0, 0, 1, 1, gl.RGBA, gl.UNSIGNED_BYTE, pixel);  // returns once the GPU process has drawn
      bench.times.push([issued - start, performance.now() - start]);
    }
    bench.frames += 1;
  };
})()
"""


def drive(recorder: DemoRecorder, server: WebXRServer, stop: threading.Event) -> None:
    """The live session at the sim rate: the controller goes round a 16 cm circle every 4 s, clutch held."""
    period, start = recorder.control_period, time.monotonic()
    while not stop.is_set():
        t = time.monotonic() - start
        phase = 2 * math.pi * t / 4.0
        pos = (0.08 * math.cos(phase), 1.0, -0.3 + 0.08 * math.sin(phase))  # the page's frame: x right, z back
        grip = 1.0 if math.sin(phase / 2) > 0 else 0.0
        recorder.tick([TeleopMessage(t, pos, grip=grip, buttons=frozenset({"clutch"})).to_json()])
        server.publish(recorder.scene())
        time.sleep(max(0.0, start + (recorder.ticks + 1) * period - time.monotonic()))


def measure(page: HeadlessChromium, views: int, seconds: float) -> tuple[float, list[list[float]]]:
    """Frames/s with ``views`` per frame, then the [JS ms, whole ms] of each frame of a second, timed, stretch."""
    page.evaluate(f"bench.views = {views}; bench.finish = false")
    time.sleep(1.0)  # the first frames of a new layout
    frames0, clock0 = page.evaluate("[bench.frames, performance.now()]")
    time.sleep(seconds)
    frames1, clock1 = page.evaluate("[bench.frames, performance.now()]")
    page.evaluate("bench.times = []; bench.finish = true")
    time.sleep(seconds)
    return (frames1 - frames0) / ((clock1 - clock0) / 1000), page.evaluate("bench.finish = false; bench.times")


def summary(views: int, rates: list[float], times: list[list[float]]) -> str:
    js, whole = ([t[k] for t in times] for k in (0, 1))

    def p95(values: list[float]) -> float:
        return statistics.quantiles(values, n=20)[-1]

    return (
        f"| {views} | {statistics.median(rates):.0f} | {statistics.median(whole):.1f} | {p95(whole):.1f} "
        f"| {statistics.median(js):.2f} | {p95(js):.2f} | {len(times)} |"
    )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--task", default="stack", help="the task whose model is drawn (stack has the most geoms)")
    parser.add_argument("--seconds", type=float, default=5.0, help="length of each measurement")
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--width", type=int, default=1280)
    parser.add_argument("--height", type=int, default=720)
    args = parser.parse_args()

    recorder = DemoRecorder(args.task, Mapping.for_device("webxr"), seed=0, device="webxr")
    server = WebXRServer(recorder.hello(), port=0, accept_input=False).start()  # the script drives, the page shows
    stop = threading.Event()
    session = threading.Thread(target=drive, args=(recorder, server, stop), daemon=True)
    session.start()
    try:
        with HeadlessChromium(server.url, args.width, args.height, extra_flags=UNLOCKED_FRAME_RATE) as page:
            page.wait_for("window.teleopStatus && teleopStatus.geomsDrawn > 0")
            error = page.evaluate("teleopStatus.error")
            if error:
                raise RuntimeError(f"the page reports: {error}")
            renderer = page.evaluate(
                "gl.getParameter(gl.getExtension('WEBGL_debug_renderer_info').UNMASKED_RENDERER_WEBGL)"
            )
            browser = page.evaluate("navigator.userAgent.match(/Chrome\\/[0-9.]+/)[0]")
            page.evaluate(INSTRUMENT)
            rates, times = {views: [] for views in VIEWS}, {views: [] for views in VIEWS}
            for _ in range(args.repeats):
                for views in VIEWS:
                    rate, timed = measure(page, views, args.seconds)
                    rates[views].append(rate)
                    times[views] += timed
            geoms = page.evaluate("teleopStatus.geomsDrawn")
    finally:
        stop.set()
        session.join(timeout=5)
        server.close()

    print(f"machine: {os.cpu_count()} cores, load average {os.getloadavg()[0]:.1f}; headless {browser}, {renderer}")
    print(
        f"page: task {args.task}, {geoms} geoms (+1 target mark) drawn per view, {args.width}x{args.height} window; "
        f"{args.repeats} repeats of {args.seconds:g} s\n"
    )
    print("| views per frame | frames/s | draw ms median | draw ms p95 | JS ms median | JS ms p95 | timed frames |")
    print("|---|---|---|---|---|---|---|")
    for views in VIEWS:
        print(summary(views, rates[views], times[views]))
    budgets = ", ".join(f"{1000 / hz:.1f} ms at {hz} Hz" for hz in HEADSET_RATES_HZ)
    print(f"\nheadset budget per frame: {budgets}")


if __name__ == "__main__":
    main()
