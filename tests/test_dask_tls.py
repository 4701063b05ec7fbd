"""A sweep on a Dask cluster that speaks TLS with mutual certificates (issue 35): the client with its certificates
runs the cases and gets the same numbers as local processes; a client without them, or one speaking plain TCP,
is refused in one line before any case is sent; a plain tcp:// address outside loopback is warned about.

The certificates are made here with the openssl command (an authority and one certificate it signs), as the
README's 'Dask over TLS' tells a user to."""

import shutil
import subprocess

import pytest

from rotor_core.cases import check_scheduler, map_cases, plain_scheduler_warning

pytestmark = pytest.mark.skipif(shutil.which("openssl") is None, reason="needs the openssl command")


def _square(payload: dict) -> dict:
    return {"y": payload["x"] ** 2}


@pytest.fixture(scope="module")
def certificates(tmp_path_factory):
    d = tmp_path_factory.mktemp("tls")

    def run(*args):
        subprocess.run(["openssl", *args], cwd=d, check=True, capture_output=True)

    run("req", "-x509", "-newkey", "rsa:2048", "-nodes", "-days", "2", "-subj", "/CN=rotor-test-ca",
        "-keyout", "ca.key", "-out", "ca.pem")  # fmt: skip
    run("req", "-newkey", "rsa:2048", "-nodes", "-subj", "/CN=localhost", "-keyout", "node.key", "-out", "node.csr")
    (d / "san.ext").write_text("subjectAltName=DNS:localhost,IP:127.0.0.1\n")
    run("x509", "-req", "-in", "node.csr", "-CA", "ca.pem", "-CAkey", "ca.key", "-CAcreateserial", "-days", "2",
        "-extfile", "san.ext", "-out", "node.pem")  # fmt: skip
    run("req", "-x509", "-newkey", "rsa:2048", "-nodes", "-days", "2", "-subj", "/CN=stranger",
        "-keyout", "other.key", "-out", "other.pem")  # fmt: skip
    return d


@pytest.fixture(scope="module")
def tls_cluster(certificates):
    from distributed import LocalCluster, Security

    d = certificates
    files = dict(tls_ca_file=str(d / "ca.pem"), require_encryption=True)
    for role in ("scheduler", "worker", "client"):
        files[f"tls_{role}_cert"], files[f"tls_{role}_key"] = str(d / "node.pem"), str(d / "node.key")
    cluster = LocalCluster(
        n_workers=1,
        threads_per_worker=1,
        processes=False,
        protocol="tls://",
        host="127.0.0.1",
        security=Security(**files),
        dashboard_address=None,
    )
    yield cluster
    cluster.close()


def _client_env(monkeypatch, d, cert="node"):
    monkeypatch.setenv("ROTOR_DASK_TLS_CA", str(d / "ca.pem"))
    monkeypatch.setenv("ROTOR_DASK_TLS_CERT", str(d / f"{cert}.pem"))
    monkeypatch.setenv("ROTOR_DASK_TLS_KEY", str(d / f"{cert}.key"))


def test_cases_run_on_a_tls_cluster_with_the_clients_certificates(tls_cluster, certificates, monkeypatch):
    address = tls_cluster.scheduler_address
    assert address.startswith("tls://")
    _client_env(monkeypatch, certificates)
    payloads = [{"x": float(k)} for k in range(6)]
    rows, backend = map_cases(_square, payloads, scheduler=address)
    assert [r["y"] for r in rows] == [k * k for k in range(6)] and backend == f"dask {address}"
    assert plain_scheduler_warning(address) is None


def test_a_client_without_the_authoritys_certificate_is_refused(tls_cluster, certificates, monkeypatch):
    address = tls_cluster.scheduler_address
    for name in ("ROTOR_DASK_TLS_CA", "ROTOR_DASK_TLS_CERT", "ROTOR_DASK_TLS_KEY"):
        monkeypatch.delenv(name, raising=False)
    with pytest.raises(ValueError, match="speaks TLS; give this client its certificates"):
        check_scheduler(address)
    _client_env(monkeypatch, certificates, cert="other")  # a certificate the cluster's authority did not sign
    with pytest.raises(ValueError, match="certificate must match"):
        check_scheduler(address, timeout_s=3.0)
    _client_env(monkeypatch, certificates)
    with pytest.raises(ValueError, match="is it a TLS scheduler"):
        check_scheduler(address.replace("tls://", "tcp://"), timeout_s=3.0)


def test_the_cli_refuses_a_tls_scheduler_without_certificates_in_one_line(tls_cluster, monkeypatch, capsys):
    from rotor_core.cli import main

    for name in ("ROTOR_DASK_TLS_CA", "ROTOR_DASK_TLS_CERT", "ROTOR_DASK_TLS_KEY"):
        monkeypatch.delenv(name, raising=False)
    rc = main(["sweep", "--f-base", "50:60:2", "--scheduler", tls_cluster.scheduler_address])
    err = capsys.readouterr().err.strip()
    assert rc == 2 and err.startswith("error: --scheduler:") and "\n" not in err, err


def test_a_plain_tcp_scheduler_outside_loopback_is_warned_about():
    assert "no authentication" in plain_scheduler_warning("tcp://10.1.2.3:8786")
    assert "no authentication" in plain_scheduler_warning("cluster.example.org:8786")
    for quiet in ("tcp://127.0.0.1:8786", "tcp://localhost:8786", "tcp://[::1]:8786", "tls://10.1.2.3:8786"):
        assert plain_scheduler_warning(quiet) is None, quiet
