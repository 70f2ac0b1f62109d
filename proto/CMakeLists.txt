# SPDX-License-Identifier: Apache-2.0
# caustics_proto: the generated protobuf + gRPC library of proto/caustics/v1.
