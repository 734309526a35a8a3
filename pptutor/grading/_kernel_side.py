"""The half of the grading protocol that runs inside the student's kernel.

The grader sends this file's *source* into the kernel once, as a module named
``_pptutor_glue`` (the sandbox cannot import :mod:`pptutor.grading`, which it
does not see), and then runs one line per request::

    __import__("_pptutor_glue").run(globals(), '<request JSON>', '<token>')

``run`` decodes the arguments (plain JSON data, numpy arrays, tuples, ``Code``
expressions evaluated in the student's namespace, and *stand-ins*: small
objects built here from plain data, such as an environment or a collision
test, that can do what the exercise needs and nothing that computes the
answer), calls the student's function, and publishes one JSON record under a
private mimetype with the request's token. The grader trusts none of it: it
decodes the record as data, with limits, and checks the values itself.

The in-process self-check (:mod:`pptutor.grading.local`) imports this module
and uses the same functions, so both ways of grading treat arguments alike.
This file must import only the standard library at module level.
"""
import json

RESULT_MIME = "text/x-pptutor-result"
MAX_DEPTH = 50


# --------------------------------------------------------------------------- results
def encode_result(value):
    """JSON text of a student's result: numbers, str, bool, None, lists, dicts, numeric arrays."""
    try:
        import numpy as np
    except Exception:  # pragma: no cover - numpy is always there in the course
        np = None

    def conv(v, depth):
        if depth > MAX_DEPTH:
            raise TypeError("result is nested too deeply")
        if v is None or isinstance(v, (bool, str)):
            return v
        if isinstance(v, int):
            return int(v)
        if isinstance(v, float):
            return float(v)
        if np is not None:
            if isinstance(v, np.ndarray):
                if v.dtype.kind not in "biuf":
                    raise TypeError(f"array of dtype {v.dtype} cannot be graded")
                return {"__ndarray__": v.tolist(), "dtype": str(v.dtype), "shape": list(v.shape)}
            if isinstance(v, np.generic):
                return conv(v.item(), depth + 1)
        if isinstance(v, (list, tuple)):
            return [conv(x, depth + 1) for x in v]
        if isinstance(v, dict):
            return {str(k): conv(x, depth + 1) for k, x in v.items()}
        raise TypeError(f"a value of type {type(v).__name__} cannot be graded")

    return json.dumps(conv(value, 0), allow_nan=True)


# --------------------------------------------------------------------------- stand-ins
class _Discrete:
    """Fallback for ``gymnasium.spaces.Discrete`` (only ``n`` and membership)."""

    def __init__(self, n):
        self.n = int(n)

    def contains(self, x):
        return isinstance(x, int) and 0 <= x < self.n

    def __repr__(self):
        return f"Discrete({self.n})"


def _discrete(n):
    try:
        from gymnasium.spaces import Discrete
        return Discrete(int(n))
    except Exception:  # pragma: no cover
        return _Discrete(n)


class TabularEnv:
    """A finite MDP behind the gymnasium API and nothing else (no model, no exact answers).

    Same observations, rewards, termination and random draws as
    :class:`pptutor.rl.FiniteMDPEnv` for the same data and seeds.
    """

    __slots__ = ("observation_space", "action_space", "_reset", "_step")

    def __init__(self, transitions, rewards, initial, terminal, horizon, time_in_obs):
        import numpy as np
        T = np.asarray(transitions, dtype=float)
        n_s, n_a = T.shape[0], T.shape[1]
        H = int(horizon)
        cum = np.cumsum(T, axis=2)
        cum[..., -1] = 2.0
        cum_init = np.cumsum(np.asarray(initial, dtype=float))
        cum_init[-1] = 2.0
        R = np.asarray(rewards, dtype=float).tolist()
        term = [bool(x) for x in terminal]
        tio = bool(time_in_obs)
        self.observation_space = _discrete(H * n_s + 1 if tio else n_s)
        self.action_space = _discrete(n_a)
        state = {"s": 0, "t": 0, "rng": None}

        def encode(t, s):
            if not tio:
                return int(s)
            return H * n_s if t >= H else int(t * n_s + s)

        def reset(seed=None, options=None):
            if seed is not None or state["rng"] is None:
                state["rng"] = np.random.default_rng(seed)
            state["s"] = int(cum_init.searchsorted(state["rng"].random(), side="right"))
            state["t"] = 0
            return encode(0, state["s"]), {"state": state["s"], "t": 0}

        def step(action):
            try:
                a = int(action)
            except (TypeError, ValueError):
                a = -1
            if a != action or not 0 <= a < n_a:
                raise ValueError(f"action must be an int in [0, {n_a}), got {action!r}")
            s = state["s"]
            s_next = int(cum[s, a].searchsorted(state["rng"].random(), side="right"))
            reward = R[s][a][s_next]
            state["s"], state["t"] = s_next, state["t"] + 1
            at_end = state["t"] >= H
            terminated = term[s_next] or (at_end and tio)
            truncated = at_end and not terminated
            return encode(state["t"], s_next), reward, terminated, truncated, {"state": s_next, "t": state["t"]}

        self._reset, self._step = reset, step

    def reset(self, *, seed=None, options=None):
        """Start an episode; ``seed`` reseeds the environment's generator."""
        return self._reset(seed, options)

    def step(self, action):
        """``(observation, reward, terminated, truncated, info)`` of one action."""
        if self._step is None:
            raise RuntimeError("call reset() first")
        return self._step(action)

    def __repr__(self):
        return f"TabularEnv(observations={self.observation_space.n}, actions={self.action_space.n})"


class BoxObstacles:
    """``is_free(q)``: True when configuration q lies outside every axis-aligned box."""

    __slots__ = ("_test",)

    def __init__(self, lower, upper):
        import numpy as np
        lo, hi = np.atleast_2d(np.asarray(lower, float)), np.atleast_2d(np.asarray(upper, float))

        def test(q):
            q = np.asarray(q, float)
            return not bool(np.any(np.all((q >= lo) & (q <= hi), axis=1)))

        self._test = test

    def __call__(self, q):
        return self._test(q)

    def __repr__(self):
        return "BoxObstacles(...)"


STANDINS = {"tabular_env": TabularEnv, "box_obstacles": BoxObstacles}


# --------------------------------------------------------------------------- arguments
def decode_args(text, namespace):
    """The (args, kwargs) of a request, with Code evaluated in ``namespace`` and stand-ins built."""
    import numpy as np

    def code(expr):
        import pptutor
        return eval(expr, dict(namespace, np=np, numpy=np, pptutor=pptutor))  # noqa: S307

    def hook(obj):
        if "__ndarray__" in obj:
            return np.array(obj["__ndarray__"], dtype=obj["dtype"]).reshape(obj["shape"])
        if "__tuple__" in obj:
            return tuple(obj["__tuple__"])
        if "__code__" in obj:
            return ("__pptutor_code__", obj["__code__"])
        if "__standin__" in obj:
            return STANDINS[obj["__standin__"]](**obj["data"])
        return obj

    def resolve(v):
        if isinstance(v, tuple) and len(v) == 2 and v[0] == "__pptutor_code__":
            return code(v[1])
        if isinstance(v, list):
            return [resolve(x) for x in v]
        if isinstance(v, tuple):
            return tuple(resolve(x) for x in v)
        if isinstance(v, dict):
            return {k: resolve(x) for k, x in v.items()}
        return v

    req = json.loads(text, object_hook=hook)
    return req, resolve


# --------------------------------------------------------------------------- calls
def _where(exc):
    """' (line L of In[k])' for the innermost frame of the exception in a notebook cell, else ''."""
    tb, found = exc.__traceback__, ""
    try:
        names = get_ipython().compile._filename_map  # noqa: F821 - IPython kernels define it
    except Exception:
        names = {}
    while tb is not None:
        count = names.get(tb.tb_frame.f_code.co_filename)
        if count is not None:
            found = f" (line {tb.tb_lineno} of In[{count}])"
        tb = tb.tb_next
    return found


def call_one(fn, args, kwargs, attrs):
    """Call ``fn`` and return the reply record (status, value or error) as a dict."""
    try:
        value = fn(*args, **kwargs)
        if attrs is not None:
            value = {a: getattr(value, a) for a in attrs}
        return {"status": "ok", "value": encode_result(value)}
    except NotImplementedError as exc:
        if type(exc).__name__ == "LibraryAnswerError":
            return {"status": "library", "message": str(exc)[:500]}
        return {"status": "not_implemented"}
    except BaseException as exc:  # SystemExit and KeyboardInterrupt included
        if type(exc).__name__ == "LibraryAnswerError":
            return {"status": "library", "message": str(exc)[:500]}
        return {"status": "error", "etype": type(exc).__name__[:100],
                "message": (str(exc)[:500] + _where(exc))}


def handle(namespace, text):
    """Answer one request (JSON text) against ``namespace``; returns the reply dict."""
    req, resolve = decode_args(text, namespace)
    name = req["name"]
    if name == "__pptutor_has__":
        return {"status": "ok", "value": encode_result(callable(namespace.get(req["calls"][0][0][0])))}
    fn = namespace.get(name)
    if not callable(fn):
        return {"status": "missing"}
    replies = []
    for args, kwargs in req["calls"]:
        try:
            a, k = resolve(args), resolve(kwargs)
        except BaseException as exc:
            return {"status": "error", "etype": type(exc).__name__, "message": "while preparing the arguments: "
                    + str(exc)[:300]}
        reply = call_one(fn, a, k, req.get("attrs"))
        if reply["status"] != "ok":
            return reply
        replies.append(reply["value"])
    return {"status": "ok", "values": replies}


def run(namespace, text, token):
    """Kernel entry point: answer the request and publish the reply with ``token``."""
    try:
        out = handle(namespace, text)
    except BaseException as exc:
        out = {"status": "error", "etype": type(exc).__name__, "message": str(exc)[:300]}
    out["token"] = token
    get_ipython().display_pub.publish(data={RESULT_MIME: json.dumps(out)}, metadata={})  # noqa: F821


def setup():
    """Once per kernel, before student code: freeze the graded-function guard (grading build)."""
    try:
        import pptutor._graded  # noqa: F401 - reads its settings now, before any cell runs
    except ImportError:
        pass
