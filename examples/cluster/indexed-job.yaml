# A Kubernetes Indexed Job: 16 shards of one study, 4 at a time, each writing its record file
# to a shared volume; `mission --shard env --shard-count 16` reads JOB_COMPLETION_INDEX.
# Merge afterwards (any pod or machine that mounts the volume):
#   mission robustness --batch 0 --out /records/merged --merge /records/records-robustness-*-of-16.csv
apiVersion: batch/v1
kind: Job
metadata:
  name: mission-robustness
spec:
  completionMode: Indexed
  completions: 16        # = --shard-count
  parallelism: 4
  backoffLimit: 2
  template:
    spec:
      restartPolicy: Never
      containers:
        - name: shard
          image: perching-mission:latest   # an image with the release `mission` binary on PATH
          command: ["mission"]
          args: ["robustness", "--batch", "0", "--threads", "2",
                 "--shard", "env", "--shard-count", "16", "--out", "/records"]
          resources:
            requests: { cpu: "2", memory: "512Mi" }
          volumeMounts:
            - { name: records, mountPath: /records }
      volumes:
        - name: records
          persistentVolumeClaim:
            claimName: mission-records   # ReadWriteMany, shared by every pod
