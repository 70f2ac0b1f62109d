# SPDX-License-Identifier: Apache-2.0
# caustics-server on Kubernetes (DESIGN.md §7): one StatefulSet replica with its SQLite
# cache on a local-disk PersistentVolume, the shared-secret token from the Secret
# caustics-token (secret.example.yaml), and a headless Service so that workers in this
# namespace reach it as caustics-server:50051. Needs Kubernetes >= 1.24 (grpc probes).
# Image: deploy/Dockerfile (uid 10001); push it where the cluster pulls from and set the
# name with kustomize `images:` (kustomization.yaml).
apiVersion: v1
kind: Service
metadata:
  name: caustics-server
  labels:
    app.kubernetes.io/name: caustics-server
    app.kubernetes.io/part-of: caustics
spec:
  # Headless: the StatefulSet's governing Service; the name resolves to the ready pod.
  # Cluster-internal only: the token travels in plain text (server/README.md), so expose
  # it outside the cluster only behind a TLS proxy.
  clusterIP: None
  selector:
    app.kubernetes.io/name: caustics-server
  ports:
    - name: grpc
      port: 50051
      targetPort: grpc
      protocol: TCP
---
apiVersion: apps/v1
kind: StatefulSet
metadata:
  name: caustics-server
  labels:
    app.kubernetes.io/name: caustics-server
    app.kubernetes.io/part-of: caustics
spec:
  serviceName: caustics-server
  # Exactly one: one SQLite file and one job queue. A second replica would get its own
  # volume, i.e. a second, unshared cache.
  replicas: 1
  selector:
    matchLabels:
      app.kubernetes.io/name: caustics-server
  template:
    metadata:
      labels:
        app.kubernetes.io/name: caustics-server
        app.kubernetes.io/part-of: caustics
    spec:
      # SIGTERM, then --grace 30 s for running jobs, plus a margin before SIGKILL
      # (as docker-compose.yml's stop_grace_period and the unit's TimeoutStopSec).
      terminationGracePeriodSeconds: 45
      automountServiceAccountToken: false
      enableServiceLinks: false
      securityContext:
        runAsNonRoot: true
        runAsUser: 10001       # the image's user `caustics`
        runAsGroup: 10001
        fsGroup: 10001         # makes the volume writable and the token file readable
        fsGroupChangePolicy: OnRootMismatch   # no recursive chown of a large DB per start
        seccompProfile:
          type: RuntimeDefault
      containers:
        - name: caustics-server
          image: caustics-server:latest
          imagePullPolicy: IfNotPresent
          command: ["/usr/local/bin/caustics-server"]
          # 0.0.0.0 inside the pod only, which the server allows only with --allow-remote
          # and the token. --threads matches the CPU request (the default, all cores,
          # would count the node's cores, not this pod's share).
          args:
            - --listen
            - 0.0.0.0:50051
            - --allow-remote
            - --token-file
            - /etc/caustics/token
            - --db
            - /var/lib/caustics/cache.db
            - --threads
            - "4"
            - --grace
            - "30"
          ports:
            - name: grpc
              containerPort: 50051
              protocol: TCP
          # grpc.health.v1.Health is always on and needs no token; no `service` asks
          # for the server's overall status ("").
          readinessProbe:
            grpc:
              port: 50051
            periodSeconds: 10
            timeoutSeconds: 5
            failureThreshold: 3
          livenessProbe:
            grpc:
              port: 50051
            initialDelaySeconds: 10
            periodSeconds: 20
            timeoutSeconds: 5
            failureThreshold: 3
          # No CPU limit (throttling would slow the bounder for nothing). Memory: the
          # payload cache (512 MiB by default), mesh uploads (--max-mesh-bytes, 256M),
          # the tables being computed.
          resources:
            requests:
              cpu: "4"
              memory: 2Gi
            limits:
              memory: 4Gi
          securityContext:
            allowPrivilegeEscalation: false
            readOnlyRootFilesystem: true
            capabilities:
              drop: ["ALL"]
          volumeMounts:
            - name: data
              mountPath: /var/lib/caustics
            - name: token
              mountPath: /etc/caustics
              readOnly: true
            - name: tmp              # SQLite's temp files; the root file system is read-only
              mountPath: /tmp
      volumes:
        - name: token
          secret:
            secretName: caustics-token
            defaultMode: 0440        # owner root, group fsGroup: readable by the server only
            items:
              - key: token
                path: token
        - name: tmp
          emptyDir:
            sizeLimit: 1Gi
  volumeClaimTemplates:
    - metadata:
        name: data
        labels:
          app.kubernetes.io/name: caustics-server
      spec:
        accessModes: ["ReadWriteOnce"]
        # A local-disk class (local-path provisioner, `kubernetes.io/no-provisioner`
        # local PVs, or a block-device class such as a cloud SSD). Never NFS, CephFS,
        # EFS or Azure Files: SQLite WAL does not work on network file systems. Rename to
        # the cluster's class.
        storageClassName: local-path
        resources:
          requests:
            storage: 20Gi
