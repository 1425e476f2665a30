# A tracksim sweep as a Kubernetes Indexed Job (docs/sweeps.md): pod I of N (JOB_COMPLETION_INDEX,
# set by Kubernetes) runs the cases k with k mod N = I; TRACKSIM_SHARD_COUNT must equal
# `completions`. Every pod writes into one results folder on a shared volume (ReadWriteMany), one
# JSON per case, and skips the cases already there, so a retried pod resumes.
#
#   kubectl apply -f deploy/k8s/sweep-job.yaml
#   kubectl wait --for=condition=complete job/tracksim-sweep --timeout=24h
#   # then, in any pod with the volume (or on a machine that mounts it):
#   tracksim sweep merge /results/paper-design
#
# The image is the repository's Dockerfile (`docker build -t tracksim .`), pushed where the
# cluster pulls from; the sweep file and its scenes are in the image under /opt/tracksim/scenes.
apiVersion: batch/v1
kind: Job
metadata:
  name: tracksim-sweep
  labels:
    app.kubernetes.io/name: tracksim-sweep
spec:
  completionMode: Indexed
  completions: 8
  parallelism: 8
  backoffLimitPerIndex: 2
  maxFailedIndexes: 0
  template:
    metadata:
      labels:
        app.kubernetes.io/name: tracksim-sweep
    spec:
      restartPolicy: Never
      containers:
        - name: sweep
          image: tracksim:latest
          imagePullPolicy: IfNotPresent
          args:
            - sweep
            - /opt/tracksim/scenes/sweeps/paper-design.sweep.toml
            - --out
            - /results/paper-design
            - --jobs
            - "2"
          env:
            # The number of shards: must equal spec.completions.
            - name: TRACKSIM_SHARD_COUNT
              value: "8"
          resources:
            requests:
              cpu: "2"
              memory: 1Gi
            limits:
              memory: 2Gi
          volumeMounts:
            - name: results
              mountPath: /results
      volumes:
        - name: results
          persistentVolumeClaim:
            claimName: tracksim-sweep-results
---
# The shared results volume: every pod of the Job mounts it at once.
apiVersion: v1
kind: PersistentVolumeClaim
metadata:
  name: tracksim-sweep-results
spec:
  accessModes:
    - ReadWriteMany
  resources:
    requests:
      storage: 5Gi
