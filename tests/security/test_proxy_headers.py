"""Issue 21 item 7: no forwarding header is trusted unless the operator names a proxy (``--forwarded-allow-ips``).

uvicorn trusts ``X-Forwarded-For`` from 127.0.0.1 by default, so a local client posing as many clients got
24 jobs past the per-client cap of 8 (now 4). The served command is started as a user starts it.
"""

from __future__ import annotations

import httpx

from app.jobs import JobLimits

from .test_serve import served  # noqa: F401 - the fixture

CAP = JobLimits().max_per_client


def _flood(port: int, n: int) -> tuple[int, list[str]]:
    """POST ``n`` FAST runs, each claiming another client address; returns (accepted, job ids) and cancels them."""
    base = f"http://127.0.0.1:{port}"
    ids = []
    with httpx.Client(base_url=base, timeout=30) as c:
        for k in range(n):
            r = c.post("/api/fast", json={"params": {"resolution_s": 0.01}},
                       headers={"X-Forwarded-For": f"203.0.113.{k + 1}", "X-Real-IP": f"203.0.113.{k + 1}",
                                "Forwarded": f"for=203.0.113.{k + 1}"})
            assert r.status_code in (202, 429), r.text[:300]
            if r.status_code == 202:
                ids.append(r.json()["id"])
            else:
                assert "per client" in r.json()["message"], r.text[:300]
        for job_id in ids:
            c.delete(f"/api/fast/{job_id}")
    return len(ids), ids


def test_forwarded_for_from_loopback_does_not_multiply_the_client_cap(served):  # noqa: F811
    port, _ = served()
    accepted, _ = _flood(port, CAP + 4)
    assert accepted == CAP, f"{accepted} jobs accepted for one connection's address; the cap is {CAP}"


def test_a_proxy_the_operator_names_is_trusted(served):  # noqa: F811
    port, _ = served("--forwarded-allow-ips", "127.0.0.1")
    accepted, _ = _flood(port, CAP + 2)
    assert accepted == CAP + 2  # each forwarded client is counted on its own, as the operator asked
