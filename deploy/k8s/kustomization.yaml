# SPDX-License-Identifier: Apache-2.0
# caustics on Kubernetes (deploy/README.md): `kubectl apply -k deploy/k8s` once the Secret
# caustics-token and the ConfigMap caustics-scene exist (render-job.yaml says how); the
# render Job is created suspended until the server is ready.
apiVersion: kustomize.config.k8s.io/v1beta1
kind: Kustomization
# namespace: caustics
resources:
  - server.yaml
  - render-job.yaml
  # - secret.example.yaml   # a public placeholder token: a throwaway test cluster only
images:
  # Where the cluster pulls the images from, e.g. newName: registry.example/caustics-server
  - name: caustics-server
    newTag: latest
  - name: caustics-render
    newTag: latest
