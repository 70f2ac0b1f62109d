# SPDX-License-Identifier: Apache-2.0
# One frame rendered as N tiles by an Indexed Job against caustics-server (DESIGN.md §7).
# Pod I runs `caustics-render --tile I/N` and writes /out/part-I.exr: a full-size EXR that
# is 0 outside its rows. Needs Kubernetes >= 1.24 (Indexed Jobs).
#
# Scene: from the ConfigMap caustics-scene, created from the files (not in
# kustomization.yaml: kustomize reads no files above this folder):
#   kubectl create configmap caustics-scene \
#     --from-file=examples/plane/scene.json --from-file=examples/plane/meshes/plane1k.obj
# A ConfigMap because the workers only read the scene and it is small; a ConfigMap holds
# at most 1 MiB in all. Bigger scenes: a ReadOnlyMany volume or an image with the scene,
# mounted at /scene the same way (network file systems are fine here: only the server's
# SQLite file must be on local disk).
#
# Merge: the N parts add up, channel by channel, to the frame (README "Tiles"; bitwise
# for equal pass counts, so the pods use the scene's spp and no --time-budget). Once the
# Job is Complete, sum /out/part-0.exr .. part-(N-1).exr on a machine that mounts
# caustics-frames. This repository has no merge command yet. A per-channel EXR sum
# does it, e.g. (not tried here) OpenImageIO's stack-based
# `oiiotool part-0.exr part-1.exr --add part-2.exr --add ... -o frame.exr`; its result
# may carry part 0's `tile*` attributes, which no longer describe the whole frame.
apiVersion: v1
kind: PersistentVolumeClaim
metadata:
  name: caustics-frames
  labels:
    app.kubernetes.io/name: caustics-render
    app.kubernetes.io/part-of: caustics
spec:
  # Pods on several nodes write their parts here: a ReadWriteMany class (NFS and the like
  # are fine for these files). Set storageClassName to the cluster's RWX class.
  accessModes: ["ReadWriteMany"]
  resources:
    requests:
      storage: 5Gi
---
apiVersion: batch/v1
kind: Job
metadata:
  name: caustics-render-plane
  labels:
    app.kubernetes.io/name: caustics-render
    app.kubernetes.io/part-of: caustics
spec:
  # Created suspended, so that `kubectl apply -k` starts no pod before the server is
  # ready (a pod that finds no server fails, and the failures use up backoffLimit).
  # Start it: kubectl patch job caustics-render-plane --type=merge -p '{"spec":{"suspend":false}}'
  suspend: true
  completionMode: Indexed
  completions: 8           # N: keep equal to the N of --tile below
  parallelism: 4           # pods at once; all of them share one server-side job per table
  backoffLimit: 8          # failed pods in all, any index; a failed index gets a new pod
  template:
    metadata:
      labels:
        app.kubernetes.io/name: caustics-render
        app.kubernetes.io/part-of: caustics
    spec:
      restartPolicy: Never
      automountServiceAccountToken: false
      enableServiceLinks: false
      securityContext:
        runAsNonRoot: true
        runAsUser: 10001
        runAsGroup: 10001
        fsGroup: 10001         # token readable, /out writable
        seccompProfile:
          type: RuntimeDefault
      containers:
        - name: caustics-render
          # Built by deploy/Dockerfile.worker (caustics-render + caustics-merge; not built
          # in this project's CI, which has no Docker daemon).
          image: caustics-render:latest
          imagePullPolicy: IfNotPresent
          command: ["/usr/local/bin/caustics-render"]
          # JOB_COMPLETION_INDEX is set by the Job controller in Indexed mode; Kubernetes
          # expands $(VAR) in args, so no shell is needed. --require-server: a pod that
          # cannot get the tables fails (and is retried) instead of computing them
          # itself, unshared. --threads matches the CPU request.
          args:
            - /scene/scene.json
            - --server
            - caustics-server:50051
            - --token-file
            - /etc/caustics/token
            - --require-server
            - --threads
            - "2"
            - --tile
            - $(JOB_COMPLETION_INDEX)/8
            - --out
            - /out/part-$(JOB_COMPLETION_INDEX).exr
            - -q
          resources:
            requests:
              cpu: "2"
              memory: 1Gi
            limits:
              memory: 4Gi
          securityContext:
            allowPrivilegeEscalation: false
            readOnlyRootFilesystem: true   # writes go to /out only (temp file, rename)
            capabilities:
              drop: ["ALL"]
          volumeMounts:
            - name: scene
              mountPath: /scene
              readOnly: true
            - name: token
              mountPath: /etc/caustics
              readOnly: true
            - name: out
              mountPath: /out
            - name: tmp
              mountPath: /tmp
      volumes:
        - name: scene
          configMap:
            name: caustics-scene
            # ConfigMap keys are file names; the items rebuild the scene's layout
            # (its "mesh" paths are relative to scene.json).
            items:
              - key: scene.json
                path: scene.json
              - key: plane1k.obj
                path: meshes/plane1k.obj
        - name: token
          secret:
            secretName: caustics-token
            defaultMode: 0440
            items:
              - key: token
                path: token
        - name: out
          persistentVolumeClaim:
            claimName: caustics-frames
        - name: tmp
          emptyDir:
            sizeLimit: 256Mi
