# motionedit-server on NVIDIA GPUs: `kubectl apply -k deploy/k8s/overlays/gpu`
# (instead of the base, not beside it). The image is the Dockerfile's CUDA
# variant (docs/deploy.md); nodes need the NVIDIA device plugin.
# `bases` and `patchesStrategicMerge` keep kustomize 2.0.3 (kubectl 1.20)
# working; newer kustomize accepts them with a deprecation warning.
apiVersion: kustomize.config.k8s.io/v1beta1
kind: Kustomization
bases:
  - ../../base
images:
  - name: motionedit
    newTag: cuda
configMapGenerator:
  - name: motionedit-config
    behavior: merge
    literals:
      - MOTIONEDIT_DEVICE=cuda
      # one GPU denoises more edits per step than two CPU cores
      - MOTIONEDIT_MAX_ACTIVE=32
patchesStrategicMerge:
  - deployment-gpu.yaml
  - hpa-gpu.yaml
