"""docs/navigator_protocol.md stays true: its example exchange validates against the message
models and is what the example client answers, and every field of every message is documented."""

from __future__ import annotations

import json
import subprocess
import sys

import pytest
from pydantic import BaseModel

from mvff.navigators import protocol
from mvff.navigators.protocol import REPLIES, REQUESTS, MessageType

from navigator_helpers import EXAMPLES, ROOT

DOC = ROOT / "docs" / "navigator_protocol.md"


def _exchange() -> list[tuple[str, str]]:
    out = []
    for line in DOC.read_text().splitlines():
        for prefix, side in (("mvff> ", "mvff"), (" nav> ", "nav")):
            if line.startswith(prefix):
                out.append((side, line[len(prefix):]))
    return out


def test_the_example_exchange_is_valid_protocol():
    exchange = _exchange()
    assert [side for side, _ in exchange] == ["mvff", "nav"] * 4 + ["mvff"]
    for side, text in exchange:
        data = json.loads(text)
        models = REQUESTS if side == "mvff" else REPLIES
        models[MessageType(data["type"])].model_validate(data)
    for (_, request), (_, reply) in zip(exchange[0::2], exchange[1::2]):
        want = protocol.REPLY_TO[MessageType(json.loads(request)["type"])][0]
        assert json.loads(reply)["type"] == want.value


def test_the_example_exchange_is_what_the_client_answers():
    exchange = _exchange()
    requests = "".join(text + "\n" for side, text in exchange if side == "mvff")
    done = subprocess.run([sys.executable, str(EXAMPLES / "starboard_client.py")], input=requests,
                          capture_output=True, text=True, timeout=60, check=True)
    replies = [json.loads(text) for side, text in exchange if side == "nav"]
    assert [json.loads(line) for line in done.stdout.splitlines()] == replies


def _fields(model: type[BaseModel], seen: set) -> set[str]:
    names = set()
    for name, info in model.model_fields.items():
        names.add(name)
        for arg in getattr(info.annotation, "__args__", ()) + (info.annotation,):
            sub = getattr(arg, "__args__", (arg,))
            for t in sub + (arg,):
                if isinstance(t, type) and issubclass(t, BaseModel) and t not in seen:
                    seen.add(t)
                    names |= _fields(t, seen)
    return names


@pytest.mark.parametrize("model", sorted({*REQUESTS.values(), *REPLIES.values()}, key=lambda m: m.__name__),
                         ids=lambda m: m.__name__)
def test_every_field_is_documented(model):
    text = DOC.read_text()
    missing = sorted(n for n in _fields(model, set()) if f"`{n}`" not in text and f".{n}`" not in text)
    assert not missing, f"{model.__name__}: fields not in {DOC.name}: {missing}"
