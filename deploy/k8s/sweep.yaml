# A `maglev sweep` as a Kubernetes Indexed Job: pod K runs shard K of N and
# writes /results/FINGERPRINT/shard-K-of-N.json atomically; merge.yaml
# joins them. Apply this file, wait, then apply merge.yaml (README: Running
# sweeps on a cluster). To change the sweep, edit SWEEP_ARGS; to change N,
# edit SHARDS and both `completions` and `parallelism` below (a test checks
# that they agree).
apiVersion: v1
kind: ConfigMap
metadata:
  name: maglev-sweep
  labels:
    app.kubernetes.io/name: maglev
data:
  # Arguments of `maglev sweep` (split on spaces), paths inside the image.
  SWEEP_ARGS: "scenarios/vehicle-fault-sweep.toml"
  SHARDS: "4"
---
# The shared directory of every shard and the merge: ReadWriteMany (NFS,
# CephFS, EFS, Filestore...), since pods of one Job land on many nodes.
apiVersion: v1
kind: PersistentVolumeClaim
metadata:
  name: maglev-results
  labels:
    app.kubernetes.io/name: maglev
spec:
  accessModes: ["ReadWriteMany"]
  resources:
    requests:
      storage: 1Gi
---
apiVersion: batch/v1
kind: Job
metadata:
  name: maglev-sweep
  labels:
    app.kubernetes.io/name: maglev
spec:
  completionMode: Indexed
  completions: 4
  parallelism: 4
  # A failed shard is retried on its own, twice; the others are unaffected
  # (Kubernetes >= 1.29; older clusters ignore it and use backoffLimit).
  backoffLimitPerIndex: 2
  podFailurePolicy:
    rules:
      # Exit 2 is bad input (scenario, options): retrying cannot help.
      - action: FailJob
        onExitCodes:
          containerName: shard
          operator: In
          values: [2]
      # A node drained or a pod preempted is not the shard's fault.
      - action: Ignore
        onPodConditions:
          - type: DisruptionTarget
            status: "True"
  template:
    metadata:
      labels:
        app.kubernetes.io/name: maglev
    spec:
      restartPolicy: Never
      securityContext:
        fsGroup: 65532
      containers:
        - name: shard
          image: maglev:0.1.0
          envFrom:
            - configMapRef:
                name: maglev-sweep
          command: ["/bin/sh", "-c"]
          # `--skip-done` leaves a shard already done alone (a resubmitted
          # Job), and `--disagreement-ok` exits 0 once the report is written
          # even if cases disagree (the merge reports them), so that only
          # real failures are retried.
          args:
            - |
              set -u
              fp=$(maglev sweep $SWEEP_ARGS --print-fingerprint) || exit 2
              mkdir -p "/results/$fp"
              exec maglev sweep $SWEEP_ARGS --shard "$JOB_COMPLETION_INDEX/$SHARDS" \
                --out "/results/$fp/shard-$JOB_COMPLETION_INDEX-of-$SHARDS.json" \
                --skip-done --disagreement-ok -j 1 --progress log --progress-every 30
          resources:
            requests:
              cpu: "1"
              memory: 256Mi
            limits:
              memory: 1Gi
          volumeMounts:
            - name: results
              mountPath: /results
      volumes:
        - name: results
          persistentVolumeClaim:
            claimName: maglev-results
