#!/usr/bin/python3
"""Reads a PyTorch checkpoint (.pt) and writes its state_dict as an lhmp tensor file.

Used by `lhmp import-torch` (docs/import-torch.md); run with Debian's /usr/bin/python3 and
python3-torch. Torch is needed only here, never by the lhmp library.

    torch_to_lhmp.py CHECKPOINT OUT

The checkpoint is a state_dict (a mapping of names to tensors), or a dict holding one under
`model_state_dict`, `state_dict`, `model`, `net` or `model_state`. It is read with
map_location="cpu" and weights_only=True (no code from the file is run). A common `module.`
prefix (DataParallel) is stripped.

The tensor file ("lhmp-tensors", version 1):

    "LHMPTNSR"   8 bytes magic
    u64          header length (little-endian)
    header       JSON: {"format": "lhmp-tensors", "version": 1, "container": KEY or "",
                        "tensors": [{"name", "dtype", "shape", "offset", "count"}]}
    payload      every tensor as little-endian float32, C order, at its byte offset

Exit codes: 0 ok, 2 usage, 3 torch missing, 4 unreadable or unsupported checkpoint.
"""

import json
import os
import struct
import sys
import tempfile

CONTAINER_KEYS = ("model_state_dict", "state_dict", "model", "net", "model_state")


def fail(code, message):
    sys.stderr.write("torch_to_lhmp: " + message + "\n")
    sys.exit(code)


def is_state_dict(obj, torch):
    return (
        isinstance(obj, dict)
        and len(obj) > 0
        and all(isinstance(k, str) and isinstance(v, torch.Tensor) for k, v in obj.items())
    )


def find_state_dict(obj, torch, path):
    if is_state_dict(obj, torch):
        return obj, ""
    if isinstance(obj, dict):
        for key in CONTAINER_KEYS:
            if key in obj and is_state_dict(obj[key], torch):
                return obj[key], key
        keys = ", ".join(sorted(str(k) for k in obj.keys())[:12])
        fail(4, "%s: no state_dict found: the checkpoint is a dict with keys [%s]; expected a "
                "mapping of names to tensors or one under %s" % (path, keys, ", ".join(CONTAINER_KEYS)))
    fail(4, "%s: no state_dict found: the checkpoint holds a %s; save model.state_dict() instead"
         % (path, type(obj).__name__))


def main(argv):
    if len(argv) != 3:
        fail(2, "usage: torch_to_lhmp.py CHECKPOINT OUT")
    src, out = argv[1], argv[2]
    try:
        import torch
    except ImportError as e:
        fail(3, "cannot import torch with %s (%s); install Debian's python3-torch "
                "(scripts/setup-deps)" % (sys.executable, e))
    if not os.path.isfile(src):
        fail(4, "%s: no such file" % src)
    try:
        try:
            obj = torch.load(src, map_location="cpu", weights_only=True)
        except TypeError:  # torch without weights_only
            obj = torch.load(src, map_location="cpu")
    except Exception as e:  # noqa: BLE001 - every load failure is reported the same way
        hint = ""
        if "Unsupported class" in str(e):
            hint = (" (it holds pickled objects beyond tensors, e.g. a whole nn.Module: re-save it "
                    "with torch.save(model.state_dict(), path))")
        fail(4, "%s: cannot read the checkpoint with torch %s%s: %s"
             % (src, torch.__version__, hint, e))
    sd, container = find_state_dict(obj, torch, src)
    names = list(sd.keys())
    if names and all(n.startswith("module.") for n in names):
        names_out = [n[len("module."):] for n in names]
    else:
        names_out = names
    entries = []
    blobs = []
    offset = 0
    for name, name_out in zip(names, names_out):
        t = sd[name].detach().cpu()
        if t.is_complex():
            fail(4, "%s: tensor '%s' is complex (%s)" % (src, name, t.dtype))
        a = t.to(torch.float32).contiguous().numpy().astype("<f4", copy=False)
        b = a.tobytes(order="C")
        entries.append({"name": name_out, "dtype": str(t.dtype).replace("torch.", ""),
                        "shape": list(t.shape), "offset": offset, "count": int(a.size)})
        blobs.append(b)
        offset += len(b)
    header = json.dumps({"format": "lhmp-tensors", "version": 1, "container": container,
                         "tensors": entries}).encode("utf-8")
    folder = os.path.dirname(os.path.abspath(out))
    fd, tmp = tempfile.mkstemp(prefix=".torch_to_lhmp.", dir=folder)
    try:
        with os.fdopen(fd, "wb") as f:
            f.write(b"LHMPTNSR")
            f.write(struct.pack("<Q", len(header)))
            f.write(header)
            for b in blobs:
                f.write(b)
        os.replace(tmp, out)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
