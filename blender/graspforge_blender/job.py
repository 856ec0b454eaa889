"""graspforge run in the background: the command line as a child process, its
progress read from its `--progress-json` lines by a thread, polled from Blender's
timer so that the interface stays responsive; cancel ends the process and leaves
nothing behind."""

import json
import os
import queue
import shutil
import subprocess
import tempfile
import threading

import bpy


class JobError(Exception):
    """graspforge could not run, or said why not, in one line."""


def find_binary(preferred=""):
    """The graspforge command: the add-on's preference, $GRASPFORGE, or PATH."""
    for candidate in (preferred, os.environ.get("GRASPFORGE", "")):
        if candidate:
            path = bpy.path.abspath(candidate)
            if os.path.isfile(path) and os.access(path, os.X_OK):
                return path
            raise JobError(f"graspforge is not at '{candidate}' (the add-on's preferences or $GRASPFORGE)")
    found = shutil.which("graspforge")
    if found is None:
        raise JobError(
            "graspforge is not installed: `cargo install --path .` in its source, "
            "or set its path in the add-on's preferences"
        )
    return found


def run_quick(binary, args):
    """A short graspforge command run to its end; its error line raised."""
    p = subprocess.run([binary, *args], capture_output=True, text=True, timeout=120)
    if p.returncode != 0:
        raise JobError(_error_line(p.stderr) or f"graspforge {args[0]} failed ({p.returncode})")
    return p.stdout


def _error_line(stderr):
    lines = [l.strip() for l in stderr.splitlines() if l.strip() and not l.startswith("{")]
    errors = [l for l in lines if l.lower().startswith("error")]
    return (errors or lines or [""])[-1]


class Synthesis:
    """One `graspforge synth` run in a folder of its own (removed by `close`)."""

    def __init__(self, binary, folder, prop_path, hand_path, grasps, grasp_type, seed):
        self.folder = folder
        self.output = os.path.join(folder, "out")
        args = [
            binary, "synth", prop_path, "--hand", hand_path, "--grasps", str(grasps),
            "--seed", str(seed), "-o", self.output, "--no-thumbnails", "--json", "--progress-json",
        ]
        if grasp_type != "all":
            args += ["--grasp-type", grasp_type]
        self.progress = 0.0
        self.stderr = []
        self.lines = queue.Queue()
        self.process = subprocess.Popen(
            args, stdout=subprocess.PIPE, stderr=subprocess.PIPE, stdin=subprocess.DEVNULL, text=True
        )
        self.reader = threading.Thread(target=self._read, daemon=True)
        self.reader.start()

    def _read(self):
        try:
            for line in self.process.stderr:
                self.lines.put(line)
        except ValueError:
            pass  # the stream was closed: the run was cancelled

    def poll(self):
        """Reads what graspforge said; True once it has ended."""
        while True:
            try:
                line = self.lines.get_nowait()
            except queue.Empty:
                break
            if line.startswith('{"progress"'):
                try:
                    self.progress = max(self.progress, float(json.loads(line)["progress"]))
                except (ValueError, KeyError):
                    pass
            else:
                self.stderr.append(line)
        return self.process.poll() is not None

    def result(self):
        """The run's summary (its --json line) and its scenes, in rank order; the
        error graspforge gave when it failed."""
        self.reader.join(timeout=5)
        self.poll()
        out = self.process.stdout.read()
        if self.process.returncode != 0:
            raise JobError(_error_line("".join(self.stderr)) or f"graspforge failed ({self.process.returncode})")
        summary = json.loads(out.strip().splitlines()[-1])
        scenes = os.path.join(self.output, "scenes")
        files = sorted(f for f in os.listdir(scenes) if f.endswith(".glb")) if os.path.isdir(scenes) else []
        if not files:
            said = [l.strip() for l in self.stderr if l.startswith("warning:")]
            raise JobError(
                (said[-1][len("warning: "):] if said else "no grasp found")
                + " (another seed, grasp type or a larger prop may give some)"
            )
        with open(os.path.join(self.output, "grasps.jsonl")) as f:
            records = [json.loads(l) for l in f if l.strip()]
        return summary, [os.path.join(scenes, f) for f in files], records

    def cancel(self):
        if self.process.poll() is None:
            self.process.kill()
            self.process.wait(timeout=10)

    def close(self):
        self.cancel()
        self.reader.join(timeout=5)
        for stream in (self.process.stdout, self.process.stderr):
            if stream is not None:
                stream.close()
        if not os.environ.get("GRASPFORGE_BLENDER_KEEP"):
            shutil.rmtree(self.folder, ignore_errors=True)


def new_folder():
    return tempfile.mkdtemp(prefix="graspforge-blender-")
