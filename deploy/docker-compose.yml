# SPDX-License-Identifier: Apache-2.0
# One caustics-server on this host (DESIGN.md §7). From the repository root:
#   head -c 32 /dev/urandom | base64 > deploy/caustics.token
#   chmod 600 deploy/caustics.token && sudo chown 10001 deploy/caustics.token  # image's uid
#   docker compose -f deploy/docker-compose.yml up -d --build
# Workers on this host: caustics-render --server 127.0.0.1:50051 (with the token).
services:
  caustics-server:
    build:
      context: ..
      dockerfile: deploy/Dockerfile
    image: caustics-server:latest
    restart: on-failure
    # SIGTERM, then up to 30 s (--grace default) for running jobs, plus a margin.
    stop_grace_period: 45s
    ports:
      - "127.0.0.1:50051:50051"   # host loopback only; widen deliberately
    volumes:
      - caustics-data:/var/lib/caustics   # a local-disk volume (never NFS: SQLite WAL)
    secrets:
      - caustics_token
secrets:
  caustics_token:
    file: ./caustics.token
volumes:
  caustics-data: {}
