"""Check deploy/k8s/sweep-job.yaml without a cluster (tests/sweep_cli.rs): it parses (PyYAML), its
Job is Indexed with the shard count the pods are told, and its pods share one volume for results.

    tests/python/run.sh check_k8s.py deploy/k8s/sweep-job.yaml
"""

import sys

import yaml


def fail(msg):
    print(f"check_k8s: {msg}", file=sys.stderr)
    sys.exit(1)


def main(path):
    with open(path, encoding="utf-8") as f:
        docs = [d for d in yaml.safe_load_all(f) if d is not None]
    jobs = [d for d in docs if d.get("kind") == "Job"]
    claims = {d["metadata"]["name"]: d for d in docs if d.get("kind") == "PersistentVolumeClaim"}
    if len(jobs) != 1:
        fail(f"{path}: expected one Job, found {len(jobs)}")
    job = jobs[0]
    if job.get("apiVersion") != "batch/v1":
        fail(f"{path}: the Job's apiVersion is {job.get('apiVersion')}, not batch/v1")
    spec = job["spec"]
    if spec.get("completionMode") != "Indexed":
        fail(f"{path}: spec.completionMode is {spec.get('completionMode')}, not Indexed")
    completions = spec.get("completions")
    if not isinstance(completions, int) or completions < 1:
        fail(f"{path}: spec.completions must be a positive integer, got {completions!r}")
    pod = spec["template"]["spec"]
    if pod.get("restartPolicy") not in ("Never", "OnFailure"):
        fail(f"{path}: a Job's pods need restartPolicy Never or OnFailure")
    (container,) = pod["containers"]
    args = container.get("args", [])
    if not args or args[0] != "sweep":
        fail(f"{path}: the container runs {args!r}, not `tracksim sweep ...`")
    env = {e["name"]: e.get("value") for e in container.get("env", [])}
    count = env.get("TRACKSIM_SHARD_COUNT")
    if count is None and "--shard-count" in args:
        count = args[args.index("--shard-count") + 1]
    if str(count) != str(completions):
        fail(f"{path}: the shard count ({count}) is not spec.completions ({completions})")
    out = args[args.index("--out") + 1] if "--out" in args else None
    mounts = {m["name"]: m["mountPath"] for m in container.get("volumeMounts", [])}
    shared = [n for n, p in mounts.items() if out and out.startswith(p.rstrip("/") + "/")]
    if not shared:
        fail(f"{path}: the results folder {out} is on no mounted volume ({mounts})")
    volume = next(v for v in pod["volumes"] if v["name"] == shared[0])
    claim = volume.get("persistentVolumeClaim", {}).get("claimName")
    if claim not in claims:
        fail(f"{path}: the results volume's claim {claim!r} is not in the file")
    if "ReadWriteMany" not in claims[claim]["spec"]["accessModes"]:
        fail(f"{path}: the claim {claim} is not ReadWriteMany: the pods cannot share it")
    print(
        f"{path}: Indexed Job {job['metadata']['name']}: {completions} shards, "
        f"results in {out} on the shared claim {claim}"
    )


if __name__ == "__main__":
    if len(sys.argv) != 2:
        fail("usage: check_k8s.py MANIFEST.yaml")
    main(sys.argv[1])
