# SPDX-License-Identifier: Apache-2.0
# EXAMPLE ONLY: the shared-secret token of caustics-server --token-file and the workers'
# --token-file (its first line, surrounding whitespace trimmed, at least 16 characters;
# server/config/token_file.h). The value below is a public placeholder: anyone who reads
# this repository knows it. Make a real one instead of applying this file:
#   head -c 32 /dev/urandom | base64 > caustics.token
#   kubectl create secret generic caustics-token --from-file=token=caustics.token
apiVersion: v1
kind: Secret
metadata:
  name: caustics-token
  labels:
    app.kubernetes.io/part-of: caustics
type: Opaque
stringData:
  token: "PLACEHOLDER-not-a-secret-replace-me"
