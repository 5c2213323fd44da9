# A mount sweep as a Kubernetes indexed Job: pod i (JOB_COMPLETION_INDEX,
# from 0) runs shard i+1 of SHARD_COUNT, which must equal `completions`
# (Kubernetes does not put the count in the environment). The shards land
# on the claim `cowcatcher-results`; merge-job.yaml merges them:
#
#   kubectl apply -f docs/cluster/sweep-job.yaml
#   kubectl wait --for=condition=complete --timeout=24h job/cowcatcher-sweep
#   kubectl apply -f docs/cluster/merge-job.yaml
#
# The image is docs/cluster/Dockerfile's (`docker build -f
# docs/cluster/Dockerfile -t cowcatcher:latest .`, pushed where the cluster
# pulls from). Change the grid with the TILTS, HEIGHTS and SCENARIOS
# variables of the container.
apiVersion: v1
kind: PersistentVolumeClaim
metadata:
  name: cowcatcher-results
spec:
  accessModes: [ReadWriteMany]
  resources:
    requests:
      storage: 1Gi
---
apiVersion: batch/v1
kind: Job
metadata:
  name: cowcatcher-sweep
spec:
  completionMode: Indexed
  completions: 8
  parallelism: 8
  backoffLimit: 8
  template:
    spec:
      restartPolicy: Never
      containers:
        - name: sweep
          image: cowcatcher:latest
          env:
            - name: SHARD_COUNT
              value: "8"
            - name: RESULTS
              value: /results
          command: ["/bin/sh", "-c"]
          args:
            - |
              set -eu
              cowcatcher sweep ${SCENARIOS:-/opt/cowcatcher/scenarios/*.toml} \
                --tilt-deg "${TILTS:-0:30:2}" --height-m "${HEIGHTS:-0.3:1.2:0.1}" \
                --shard auto --jobs 2 \
                --out "$RESULTS/shard-$JOB_COMPLETION_INDEX"
          resources:
            requests:
              cpu: "2"
          volumeMounts:
            - name: results
              mountPath: /results
      volumes:
        - name: results
          persistentVolumeClaim:
            claimName: cowcatcher-results
