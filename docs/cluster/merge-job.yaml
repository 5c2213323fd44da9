# Merges the shards of sweep-job.yaml into the whole sweep's CSV, heatmaps
# and summary, in /results/whole on the claim `cowcatcher-results`. Apply
# it once job/cowcatcher-sweep is complete (see sweep-job.yaml).
apiVersion: batch/v1
kind: Job
metadata:
  name: cowcatcher-merge
spec:
  backoffLimit: 2
  template:
    spec:
      restartPolicy: Never
      containers:
        - name: merge
          image: cowcatcher:latest
          env:
            - name: RESULTS
              value: /results
          command: ["/bin/sh", "-c"]
          args:
            - |
              set -eu
              cowcatcher sweep merge "$RESULTS"/shard-* --out "$RESULTS/whole"
          volumeMounts:
            - name: results
              mountPath: /results
      volumes:
        - name: results
          persistentVolumeClaim:
            claimName: cowcatcher-results
