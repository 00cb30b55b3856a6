"""What the hostile Python tests share about running brdfmapd: a free loopback port, waiting until
a started daemon listens, and stopping it (SIGTERM, then SIGKILL after a grace period)."""
import socket
import subprocess
import time


def free_port():
    """A TCP port on 127.0.0.1 that nothing listens on now."""
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def wait_until_listening(proc, port, timeout=20.0):
    """Returns once 127.0.0.1:`port` accepts a connection; raises RuntimeError when `proc` exits
    first or `timeout` seconds pass."""
    deadline = time.time() + timeout
    while time.time() < deadline:
        try:
            with socket.create_connection(("127.0.0.1", port), timeout=1):
                return
        except OSError:
            if proc.poll() is not None:
                raise RuntimeError("brdfmapd exited " + str(proc.returncode))
            time.sleep(0.05)
    raise RuntimeError("brdfmapd did not listen")


def stop_process(proc, grace=15.0):
    """SIGTERM, and SIGKILL when `proc` has not exited after `grace` seconds."""
    proc.terminate()
    try:
        proc.wait(grace)
    except subprocess.TimeoutExpired:
        proc.kill()
        proc.wait()


def read_until_closed(sock):
    """Everything `sock` receives until the peer closes it (or the connection fails)."""
    answer = b""
    try:
        while True:
            chunk = sock.recv(65536)
            if not chunk:
                break
            answer += chunk
    except OSError:
        pass
    return answer
