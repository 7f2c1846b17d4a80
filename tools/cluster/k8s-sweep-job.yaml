# A dnmm sweep as a Kubernetes indexed job: pod K runs shard K of `completions`, writing
# /parts/part-K.csv to a shared volume; a failed pod is run again (backoffLimit). When the job
# is complete, merge the parts (e.g. from a pod that mounts the same claim):
#   dnmm sweep merge /parts/part-*.csv --out /parts/all.csv
# The image holds the dnmm binary and tools/cluster/dnmm-shard.sh on its PATH.
apiVersion: batch/v1
kind: Job
metadata:
  name: dnmm-sweep
spec:
  completionMode: Indexed
  completions: 16
  parallelism: 16
  backoffLimit: 16
  template:
    spec:
      restartPolicy: Never
      containers:
        - name: shard
          image: registry.example.org/dnmm:latest
          command: ["dnmm-shard.sh"]
          args: ["--scenario", "bounded-orientation", "--engine", "physical",
                 "--draws", "200", "--seed", "1",
                 "--set", "arm.initial_joints_rad[0]=-3.14159..3.14159"]
          env:
            - name: DNMM_SHARDS # must equal completions
              value: "16"
            - name: DNMM_PARTS
              value: /parts
          resources:
            requests: { cpu: "1" }
            limits: { cpu: "1" }
          volumeMounts:
            - { name: parts, mountPath: /parts }
      volumes:
        - name: parts
          persistentVolumeClaim: { claimName: dnmm-parts }
