"""Generated stubs of grpc.health.v1 (written at build time from grpc-proto's health.proto)."""
