# Joins the shards of the sweep in sweep.yaml (apply after that Job is
# complete): /results/FINGERPRINT/merged.json, and on its log what each
# shard contributed and the sweep's summary. Exit 0 when every case agrees,
# 1 when some disagree (the report is written), 2 when shards are missing
# (it names them; see README for the resubmission).
apiVersion: batch/v1
kind: Job
metadata:
  name: maglev-merge
  labels:
    app.kubernetes.io/name: maglev
spec:
  completions: 1
  backoffLimit: 0
  template:
    metadata:
      labels:
        app.kubernetes.io/name: maglev
    spec:
      restartPolicy: Never
      securityContext:
        fsGroup: 65532
      containers:
        - name: merge
          image: maglev:0.1.0
          envFrom:
            - configMapRef:
                name: maglev-sweep
          command: ["/bin/sh", "-c"]
          args:
            - |
              set -u
              fp=$(maglev sweep $SWEEP_ARGS --print-fingerprint) || exit 2
              exec maglev merge "/results/$fp"/shard-*-of-"$SHARDS".json \
                --out "/results/$fp/merged.json"
          resources:
            requests:
              cpu: "1"
              memory: 256Mi
          volumeMounts:
            - name: results
              mountPath: /results
      volumes:
        - name: results
          persistentVolumeClaim:
            claimName: maglev-results
