#!/usr/bin/env python3
"""Ros.NodeMatchesPredict: graspvs_ros against graspvs itself, on a real roscore (docs/ros.md).

Starts roscore on a free port (its own ROS_MASTER_URI, ROS_HOME and ROS_LOG_DIR in a temporary
folder; every process it started is stopped at the end, on failure too), then:
  1. bad parameters: the node exits non-zero with a message naming the parameter (and the path);
  2. the node through apps/graspvs_ros/launch/graspvs.launch (image remapped, gains 0.5 and 2, a
     desired image file): Cornell photos published as bgr8, rgb8 and mono8 sensor_msgs/Image; each
     ~grasp equals `graspvs predict --image IMG --json` on the same image (1e-4 px), each ~velocity
     the VS model's `servo-stream` velocity times the gains, the stamps and frame ids the input's;
     a frame in another encoding and a truncated one are dropped with an error and the node goes on;
  3. a VS-only node without a desired view: no velocity and one warning, until a `desired` message;
  4. the end-to-end rate: 640x480 frames published at --rate-hz for --rate-seconds; results per
     second and latency (stamp to receipt) are printed, as one JSON line at the end.
Needs Debian's python3-rospy, python3-opencv and the message packages (GRASPVS_ROS=1 scripts/setup.sh);
a missing piece is a failure, never a skip.

  node_test.py --graspvs build/graspvs --node build/graspvs_ros --source . \
      --sample datasets/cornell-sample --grasp RUN --vs RUN [--rate-hz 60 --rate-seconds 10]
"""
import argparse
import concurrent.futures
import ctypes
import json
import os
import re
import signal
import socket
import statistics
import subprocess
import sys
import tempfile
import threading
import time

GRASP_FIELDS = "x,y,w,h,theta_deg,x1,y1,x2,y2,x3,y3,x4,y4"


class Failure(Exception):
    pass


def check(cond, what):
    if not cond:
        raise Failure(what)


def parse_args():
    a = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    a.add_argument("--graspvs", required=True)
    a.add_argument("--node", required=True, help="the graspvs_ros binary")
    a.add_argument("--source", required=True, help="the repository (for the launch file and defaults.cc)")
    a.add_argument("--sample", required=True, help="the Cornell sample (pcd0100r.png ...)")
    a.add_argument("--grasp", required=True, help="grasp run folder or .pt")
    a.add_argument("--vs", required=True, help="VS run folder or .pt")
    a.add_argument("--threads", type=int, default=1, help="the node's ~threads")
    a.add_argument("--rate-hz", type=float, default=60.0)
    a.add_argument("--rate-seconds", type=float, default=10.0)
    a.add_argument("--keep", action="store_true", help="keep the temporary folder (logs)")
    return a.parse_args()


# --- processes: each in its own session, killed with everything below it at the end --------------

_libc = ctypes.CDLL("libc.so.6", use_errno=True)


def _die_with_parent():
    _libc.prctl(1, signal.SIGTERM)  # PR_SET_PDEATHSIG: a test killed outright takes them along


class Processes:
    def __init__(self):
        self.started = []  # (Popen, log file)

    def start(self, cmd, env, log_path):
        log = open(log_path, "w")
        p = subprocess.Popen(cmd, env=env, stdout=log, stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL,
                             start_new_session=True, preexec_fn=_die_with_parent)
        self.started.append((p, log))
        return p

    @staticmethod
    def _descendants(pids):
        children = {}
        for d in os.listdir("/proc"):
            if not d.isdigit():
                continue
            try:
                with open(f"/proc/{d}/stat") as f:
                    stat = f.read()
                ppid = int(stat[stat.rindex(")") + 2:].split()[1])
            except (OSError, ValueError, IndexError):
                continue
            children.setdefault(ppid, []).append(int(d))
        out, todo = [], list(pids)
        while todo:
            pid = todo.pop()
            for c in children.get(pid, []):
                out.append(c)
                todo.append(c)
        return out

    def stop(self, p, grace=10.0):
        """SIGINT (roslaunch and roscore shut their nodes down on it), then SIGKILL to what is left."""
        tree = [p.pid] + self._descendants([p.pid])
        for pid in tree:
            try:
                os.kill(pid, signal.SIGINT)
            except ProcessLookupError:
                pass
        try:
            p.wait(timeout=grace)
        except subprocess.TimeoutExpired:
            pass
        deadline = time.time() + 2
        for pid in tree:
            while time.time() < deadline:
                try:
                    os.kill(pid, 0)
                except ProcessLookupError:
                    break
                time.sleep(0.05)
            try:
                os.kill(pid, signal.SIGKILL)
            except ProcessLookupError:
                pass
        if p.poll() is None:
            p.wait()

    def stop_all(self):
        for p, log in reversed(self.started):
            self.stop(p)
            log.close()
        self.started = []


def free_port():
    s = socket.socket()
    s.bind(("127.0.0.1", 0))
    port = s.getsockname()[1]
    s.close()
    return port


def tail(path, n=40):
    try:
        with open(path, errors="replace") as f:
            return "".join(f.readlines()[-n:])
    except OSError:
        return "(no log)"


def read(path):
    with open(path, errors="replace") as f:
        return f.read()


# --- the references: graspvs itself on the same images ------------------------------------------

def run_json_lines(cmd):
    p = subprocess.run(cmd, capture_output=True, text=True, timeout=180)
    if p.returncode != 0:
        raise Failure(f"{' '.join(cmd)}: exit {p.returncode}: {p.stderr.strip()[-2000:]}")
    return [json.loads(line) for line in p.stdout.splitlines() if line.strip()]


def predict_reference(graspvs, threads, grasp, image):
    # At the node's thread count: LibTorch's sums run in another order with another one (~1e-4 px).
    out = run_json_lines([graspvs, "-q", "--threads", str(threads), "predict", "--checkpoint", grasp, "--image", image, "--json"])
    return out[0]["rect"]


def velocity_reference(graspvs, threads, vs, desired, image):
    lines = run_json_lines([graspvs, "-q", "--threads", str(threads), "servo-stream", "--vs-checkpoint", vs, "--desired", desired,
                            "--video", image, "--max-frames", "1"])
    frames = [line for line in lines if "frame" in line]
    check(len(frames) == 1, f"servo-stream on {image}: {len(frames)} frame lines")
    return frames[0]["v"]


def grasp_vector(rect):
    return [rect["x"], rect["y"], rect["w"], rect["h"], rect["theta_deg"]] + [c for xy in rect["corners"] for c in xy]


def config_default(source, key):
    """servo.lambda_linear's default as lib/graspvs/config/defaults.cc has it."""
    text = read(os.path.join(source, "lib/graspvs/config/defaults.cc"))
    servo = text[text.index("\nservo:"):]
    return float(re.search(r"\n  %s: *([0-9.eE+-]+)" % key, servo).group(1))


def main():
    args = parse_args()
    import cv2  # python3-opencv
    import numpy as np

    tmp = tempfile.mkdtemp(prefix="graspvs_ros_test.")
    port = free_port()
    env = dict(os.environ)
    env.pop("ROS_HOSTNAME", None)
    env.update(ROS_MASTER_URI=f"http://127.0.0.1:{port}", ROS_IP="127.0.0.1", ROS_HOME=tmp,
               ROS_LOG_DIR=os.path.join(tmp, "log"),
               ROS_PACKAGE_PATH=os.path.join(args.source, "apps", "graspvs_ros") + ":/usr/share",
               PYTHONUNBUFFERED="1")
    os.environ.update(env)  # rospy (this process) reads them at init_node
    os.environ.pop("ROS_HOSTNAME", None)
    procs = Processes()

    def on_signal(sig, _frame):
        raise SystemExit(f"signal {sig}")

    signal.signal(signal.SIGTERM, on_signal)
    signal.signal(signal.SIGINT, on_signal)
    logs = {}
    summary = {}
    try:
        # python3-rospy and the messages: imported after the environment is set.
        import rospy
        import rosgraph
        from geometry_msgs.msg import PolygonStamped, TwistStamped
        from sensor_msgs.msg import Image
        from std_msgs.msg import Float64MultiArray

        t_start = time.time()
        logs["roscore"] = os.path.join(tmp, "roscore.log")
        roscore = procs.start(["roscore", "-p", str(port)], env, logs["roscore"])
        deadline = time.time() + 60
        while not rosgraph.is_master_online(master_uri=env["ROS_MASTER_URI"]):
            check(roscore.poll() is None, f"roscore exited ({roscore.returncode}):\n{tail(logs['roscore'])}")
            check(time.time() < deadline, "roscore did not come up in 60 s:\n" + tail(logs["roscore"]))
            time.sleep(0.2)
        print(f"roscore on port {port} ({time.time() - t_start:.1f} s)", flush=True)

        sample = lambda n: os.path.join(args.sample, f"pcd{n:04d}r.png")
        desired = sample(153)
        for n in list(range(100, 110)) + [153]:
            check(os.path.isfile(sample(n)), f"{sample(n)} is missing (the Cornell sample: scripts/setup.sh)")
        images = {n: cv2.imread(sample(n), cv2.IMREAD_COLOR) for n in range(100, 110)}
        check(all(im is not None and im.shape == (480, 640, 3) for im in images.values()),
              "the sample photos are not 640x480 colour images")
        # mono8: the node widens it to BGR (cv_bridge); graspvs reads the same grey in three channels
        # (a 3-channel PNG: servo-stream's video reader takes colour frames only).
        gray = cv2.cvtColor(images[105], cv2.COLOR_BGR2GRAY)
        gray_path = os.path.join(tmp, "pcd0105_gray.png")
        cv2.imwrite(gray_path, cv2.cvtColor(gray, cv2.COLOR_GRAY2BGR))
        # (name, path graspvs reads, pixels published, encoding)
        frames = [(f"pcd{n:04d}r bgr8", sample(n), images[n], "bgr8") for n in (100, 101, 102, 103)]
        frames.append(("pcd0104r rgb8", sample(104), np.ascontiguousarray(images[104][:, :, ::-1]), "rgb8"))
        frames.append(("pcd0105r mono8", gray_path, gray, "mono8"))

        # The references, two at a time (graspvs loads its model anew for each).
        pool = concurrent.futures.ThreadPoolExecutor(2)
        grasp_refs = {name: pool.submit(predict_reference, args.graspvs, args.threads, args.grasp, path)
                      for name, path, _, _ in frames}
        v_refs = {name: pool.submit(velocity_reference, args.graspvs, args.threads, args.vs, desired, path)
                  for name, path, _, _ in frames}

        # 1. Bad parameters: a clear ROS_FATAL naming the parameter (and the path), exit non-zero.
        def bad(name, params, *needles):
            cmd = [args.node, f"__name:=bad_{name}"] + [f"_{k}:={v}" for k, v in params.items()]
            p = subprocess.run(cmd, env=env, capture_output=True, text=True, timeout=120)
            out = p.stdout + p.stderr
            check(p.returncode != 0, f"bad parameters ({name}): exit 0\n{out}")
            for needle in needles:
                check(needle in out, f"bad parameters ({name}): the message does not name {needle!r}:\n{out}")
            check("FATAL" in out, f"bad parameters ({name}): no FATAL line:\n{out}")
            line = [s for s in out.splitlines() if "FATAL" in s][0]
            print(f"bad parameters, {name}: exit {p.returncode}: {line.strip()}", flush=True)

        bad("no_checkpoint", {}, "~grasp_checkpoint", "~vs_checkpoint")
        missing = os.path.join(tmp, "no_such_run")
        bad("unreadable_checkpoint", {"grasp_checkpoint": missing}, "~grasp_checkpoint", missing)
        bad("vs_as_grasp", {"grasp_checkpoint": args.vs}, "~grasp_checkpoint", "not a grasp CNN")
        bad("threads", {"grasp_checkpoint": args.grasp, "threads": 0}, "~threads")
        bad("desired_unreadable", {"vs_checkpoint": args.vs, "desired_image": missing + ".png"},
            "~desired_image", missing + ".png")

        # 2. The node through its launch file.
        lin, ang = 0.5, 2.0
        logs["node"] = os.path.join(tmp, "roslaunch.log")
        launch = procs.start(
            ["roslaunch", "--wait", "graspvs_ros", "graspvs.launch", f"grasp_checkpoint:={args.grasp}",
             f"vs_checkpoint:={args.vs}", f"desired_image:={desired}", f"lambda_linear:={lin}",
             f"lambda_angular:={ang}", f"threads:={args.threads}", "image:=/camera/image_raw",
             f"bin:={args.node}"], env, logs["node"])

        rospy.init_node("graspvs_ros_test", anonymous=True, disable_signals=True)
        lock = threading.Condition()
        got = {"grasp": [], "polygon": [], "velocity": []}

        def keep(kind):
            def cb(msg):
                with lock:
                    got[kind].append((time.time(), msg))
                    lock.notify_all()
            return cb

        subs = [rospy.Subscriber("/graspvs_ros/grasp", Float64MultiArray, keep("grasp"), queue_size=1000,
                                 tcp_nodelay=True),
                rospy.Subscriber("/graspvs_ros/grasp_polygon", PolygonStamped, keep("polygon"), queue_size=1000,
                                 tcp_nodelay=True),
                rospy.Subscriber("/graspvs_ros/velocity", TwistStamped, keep("velocity"), queue_size=1000,
                                 tcp_nodelay=True)]
        pub = rospy.Publisher("/camera/image_raw", Image, queue_size=2, tcp_nodelay=True)

        def wait_connected(pub, subs, proc, log, seconds=120):
            deadline = time.time() + seconds
            while not (pub.get_num_connections() >= 1 and all(s.get_num_connections() >= 1 for s in subs)):
                check(proc.poll() is None, f"the node exited ({proc.returncode}):\n{tail(log)}")
                check(time.time() < deadline, f"the node did not connect in {seconds} s:\n{tail(log)}")
                time.sleep(0.1)

        wait_connected(pub, subs, launch, logs["node"])
        print(f"node up through roslaunch ({time.time() - t_start:.1f} s since the start)", flush=True)

        def to_msg(pixels, encoding, stamp, frame_id="camera_optical"):
            m = Image()
            m.header.stamp = stamp
            m.header.frame_id = frame_id
            m.height, m.width = pixels.shape[:2]
            m.encoding = encoding
            m.is_bigendian = 0
            m.step = m.width * (1 if pixels.ndim == 2 else pixels.shape[2]) * pixels.dtype.itemsize
            m.data = pixels.tobytes()
            return m

        def clear():
            with lock:
                for v in got.values():
                    v.clear()

        def wait_for(counts, seconds):
            """Until got[kind] holds counts[kind] messages; False on time-out."""
            deadline = time.time() + seconds
            with lock:
                while not all(len(got[k]) >= n for k, n in counts.items()):
                    left = deadline - time.time()
                    if left <= 0:
                        return False
                    lock.wait(left)
            return True

        max_grasp_err = max_poly_err = max_v_err = 0.0
        for i, (name, path, pixels, encoding) in enumerate(frames):
            clear()
            stamp = rospy.Time(1_700_000_000 + i, 123_456_000 + i)
            frame_id = f"camera_{i}"
            pub.publish(to_msg(pixels, encoding, stamp, frame_id))
            check(wait_for({"grasp": 1, "polygon": 1, "velocity": 1}, 30),
                  f"{name}: no result in 30 s (got {[(k, len(v)) for k, v in got.items()]}):\n{tail(logs['node'])}")
            time.sleep(0.05)  # anything more would be a second answer
            with lock:
                check(all(len(v) == 1 for v in got.values()), f"{name}: more than one answer: "
                      f"{[(k, len(v)) for k, v in got.items()]}")
                grasp, polygon, velocity = got["grasp"][0][1], got["polygon"][0][1], got["velocity"][0][1]
            check(len(grasp.layout.dim) == 1 and grasp.layout.dim[0].label == GRASP_FIELDS and
                  grasp.layout.dim[0].size == 13 and len(grasp.data) == 13, f"{name}: ~grasp's layout: {grasp.layout}")
            want = grasp_vector(grasp_refs[name].result())
            err = max(abs(a - b) for a, b in zip(grasp.data, want))
            check(err <= 1e-4, f"{name}: ~grasp {list(grasp.data)} != graspvs predict {want} (max diff {err:g})")
            max_grasp_err = max(max_grasp_err, err)
            for m, kind in ((polygon, "~grasp_polygon"), (velocity, "~velocity")):
                check(m.header.stamp == stamp and m.header.frame_id == frame_id,
                      f"{name}: {kind}'s header {m.header.stamp.to_nsec()} {m.header.frame_id!r} is not the "
                      f"image's {stamp.to_nsec()} {frame_id!r}")
            check(len(polygon.polygon.points) == 4, f"{name}: {len(polygon.polygon.points)} polygon points")
            poly = [c for p in polygon.polygon.points for c in (p.x, p.y)]
            check(all(p.z == 0 for p in polygon.polygon.points), f"{name}: polygon z is not 0")
            perr = max(abs(a - b) for a, b in zip(poly, want[5:]))
            check(perr <= 1e-3, f"{name}: ~grasp_polygon {poly} != the corners {want[5:]} (float32; diff {perr:g})")
            max_poly_err = max(max_poly_err, perr)
            v = v_refs[name].result()
            t = velocity.twist
            got_v = [t.linear.x, t.linear.y, t.linear.z, t.angular.x, t.angular.y, t.angular.z]
            want_v = [lin * x for x in v[:3]] + [ang * x for x in v[3:]]
            verr = max(abs(a - b) for a, b in zip(got_v, want_v))
            scale = max(1e-6, max(abs(x) for x in want_v))
            check(verr <= 1e-6 + 1e-4 * scale,
                  f"{name}: ~velocity {got_v} != gains ({lin}, {ang}) x servo-stream's {v} (diff {verr:g})")
            max_v_err = max(max_v_err, verr)
            print(f"{name}: grasp matches predict (max diff {err:.2g} px), velocity matches servo-stream x gains "
                  f"(max diff {verr:.2g}), stamps match", flush=True)

        # Bad frames: dropped with an error; the node answers the next good one.
        bad_frames = [("32FC1", to_msg(np.zeros((480, 640), np.float32), "32FC1", rospy.Time(1_800_000_000))),
                      ("truncated bgr8", to_msg(images[100], "bgr8", rospy.Time(1_800_000_001)))]
        bad_frames[1][1].data = bad_frames[1][1].data[:1000]
        for what, msg in bad_frames:
            clear()
            pub.publish(msg)
            check(not wait_for({"grasp": 1}, 1.5) and not got["velocity"], f"a {what} frame got an answer")
            check(launch.poll() is None, f"the node exited after a {what} frame:\n{tail(logs['node'])}")
        clear()
        stamp = rospy.Time(1_800_000_002)
        pub.publish(to_msg(images[100], "bgr8", stamp))
        check(wait_for({"polygon": 1, "velocity": 1}, 30), "no answer to a good frame after the bad ones")
        check(got["polygon"][0][1].header.stamp == stamp, "the answer after the bad frames is not the good frame's")
        node_log = read(logs["node"])
        check("is not one graspvs_ros takes (rgb8, bgr8, mono8)" in node_log,
              "the node logged no error for the 32FC1 frame:\n" + tail(logs["node"]))
        print("bad frames (32FC1, truncated): dropped with an error, the node answers the next one", flush=True)

        # 4. The end-to-end rate on 640x480 bgr8 frames.
        clear()
        msgs = [to_msg(images[n], "bgr8", rospy.Time(0)) for n in range(100, 110)]
        sent = []
        period = 1.0 / args.rate_hz
        t0 = time.time()
        next_t = t0
        i = 0
        while time.time() - t0 < args.rate_seconds:
            m = msgs[i % len(msgs)]
            m.header.stamp = rospy.Time.from_sec(time.time())
            pub.publish(m)
            sent.append(m.header.stamp.to_nsec())
            i += 1
            next_t += period
            delay = next_t - time.time()
            if delay > 0:
                time.sleep(delay)
        t_pub = time.time() - t0
        time.sleep(1.0)  # the last answers
        with lock:
            polys = list(got["polygon"])
            vels = list(got["velocity"])
            grasps = list(got["grasp"])
        sent_set = set(sent)
        check(polys and vels, "no answers during the rate run")
        check(all(m.header.stamp.to_nsec() in sent_set for _, m in polys + vels),
              "an answer with a stamp that was not published")
        lat = sorted((t - m.header.stamp.to_sec()) * 1e3 for t, m in polys)
        vlat = sorted((t - m.header.stamp.to_sec()) * 1e3 for t, m in vels)
        pct = lambda xs, q: xs[min(len(xs) - 1, int(q * len(xs)))]
        summary = {
            "image": "640x480 bgr8", "publish_hz": args.rate_hz, "seconds": round(t_pub, 2),
            "published": len(sent), "published_per_s": round(len(sent) / t_pub, 1),
            "grasp_per_s": round(len(grasps) / t_pub, 1), "velocity_per_s": round(len(vels) / t_pub, 1),
            "latency_ms": {"p50": round(statistics.median(lat), 1), "p95": round(pct(lat, 0.95), 1),
                           "max": round(lat[-1], 1)},
            "velocity_latency_ms": {"p50": round(statistics.median(vlat), 1), "p95": round(pct(vlat, 0.95), 1)},
            "threads": args.threads, "grasp": args.grasp, "vs": args.vs,
            "cpu": next((l.split(":", 1)[1].strip() for l in read("/proc/cpuinfo").splitlines()
                         if l.startswith("model name")), "?"), "cores": os.cpu_count(),
        }
        print(f"rate: published {summary['published_per_s']} frames/s for {t_pub:.1f} s; node answered "
              f"{summary['grasp_per_s']} grasps/s and {summary['velocity_per_s']} velocities/s; "
              f"latency stamp -> receipt p50 {summary['latency_ms']['p50']} ms, p95 {summary['latency_ms']['p95']} ms",
              flush=True)
        procs.stop(launch)

        # 3. A VS-only node without a desired view: no velocity and one warning, until `desired` gives one.
        logs["vs_only"] = os.path.join(tmp, "vs_only.log")
        vs_only = procs.start([args.node, "__name:=graspvs_vs_only", f"_vs_checkpoint:={args.vs}",
                               "image:=/vs_only/image", "desired:=/vs_only/desired"], env, logs["vs_only"])
        got_v = []
        vs_lock = threading.Condition()

        def keep_v(msg):
            with vs_lock:
                got_v.append(msg)
                vs_lock.notify_all()

        vsub = rospy.Subscriber("/graspvs_vs_only/velocity", TwistStamped, keep_v, queue_size=100, tcp_nodelay=True)
        vpub = rospy.Publisher("/vs_only/image", Image, queue_size=2, tcp_nodelay=True)
        dpub = rospy.Publisher("/vs_only/desired", Image, queue_size=1, tcp_nodelay=True, latch=True)
        wait_connected(vpub, [vsub], vs_only, logs["vs_only"])
        deadline = time.time() + 30
        while dpub.get_num_connections() < 1:
            check(time.time() < deadline, "the VS-only node does not subscribe to desired")
            time.sleep(0.1)
        for k in range(2):
            vpub.publish(to_msg(images[100], "bgr8", rospy.Time(1_900_000_000 + k)))
            time.sleep(1.0)
        check(not got_v, "a velocity without a desired view")
        warnings = read(logs["vs_only"]).count("no desired view yet")
        check(warnings == 1, f"'no desired view yet' logged {warnings} times, not once:\n{tail(logs['vs_only'])}")
        check(not any(t == "/graspvs_vs_only/grasp" for t, _ in rospy.get_published_topics()),
              "a VS-only node advertises ~grasp")
        dpub.publish(to_msg(cv2.imread(desired, cv2.IMREAD_COLOR), "bgr8", rospy.Time(1_900_000_010)))
        deadline = time.time() + 30
        while "desired view from" not in read(logs["vs_only"]):
            check(time.time() < deadline, "the VS-only node did not take the desired message:\n" + tail(logs["vs_only"]))
            time.sleep(0.05)
        stamp = rospy.Time(1_900_000_020)
        vpub.publish(to_msg(images[100], "bgr8", stamp))
        with vs_lock:
            vs_lock.wait_for(lambda: got_v, 30)
        check(got_v, "no velocity after the desired message:\n" + tail(logs["vs_only"]))
        m = got_v[0]
        check(m.header.stamp == stamp, "the velocity's stamp is not the image's")
        dl, da = config_default(args.source, "lambda_linear"), config_default(args.source, "lambda_angular")
        v = v_refs["pcd0100r bgr8"].result()
        t = m.twist
        got_vv = [t.linear.x, t.linear.y, t.linear.z, t.angular.x, t.angular.y, t.angular.z]
        want_v = [dl * x for x in v[:3]] + [da * x for x in v[3:]]
        verr = max(abs(a - b) for a, b in zip(got_vv, want_v))
        check(verr <= 1e-6 + 1e-4 * max(1e-6, max(abs(x) for x in want_v)),
              f"VS-only node, desired from the topic: {got_vv} != the defaults' gains ({dl}, {da}) x {v}")
        print(f"VS-only node: no velocity and one warning without a desired view; after a desired message the "
              f"velocity matches servo-stream x the default gains ({dl}, {da})", flush=True)
        procs.stop(vs_only)

        summary.update(frames_checked=len(frames), max_grasp_diff_px=max_grasp_err,
                       max_polygon_diff_px=max_poly_err, max_velocity_diff=max_v_err,
                       test_seconds=round(time.time() - t_start, 1))
        print(json.dumps({"ros_node": summary}), flush=True)
        pool.shutdown()
        return 0
    except Failure as e:
        print(f"FAIL: {e}", file=sys.stderr, flush=True)
        for name, path in logs.items():
            print(f"--- {name} log (last lines) ---\n{tail(path)}", file=sys.stderr)
        return 1
    finally:
        try:
            import rospy
            rospy.signal_shutdown("test done")
        except Exception:
            pass
        procs.stop_all()
        if args.keep:
            print(f"logs kept in {tmp}", file=sys.stderr)
        else:
            subprocess.run(["rm", "-rf", tmp])


if __name__ == "__main__":
    sys.exit(main())
