"""Generated gRPC stubs of proto/motionedit/v1/motionedit.proto (written at build time)."""
