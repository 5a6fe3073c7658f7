#!/usr/bin/env bash
# Checks of the deployment files (Dockerfile, deploy/, docs/deploy.md), run by
# ctest as DeployChecks (static) and DeployKustomize (kustomize renders).
#   tests/deploy_checks.sh [static] [kustomize]    (no argument: both)
# static:    yamllint on every manifest; promtool check rules / test rules on
#            the alerts, check config on the compose Prometheus config; the
#            Grafana dashboard parses and its PromQL parses; every motionedit_*
#            metric the dashboard, alerts, HPA and adapter rule use is one
#            server/metrics.cc exports; the Dockerfile installs from
#            scripts/packages.txt and has the runtime pieces; shell syntax.
# kustomize: `kubectl kustomize` renders deploy/k8s/base and overlays/gpu, and
#            the renders hold what docs/deploy.md promises. Exits 77 (ctest:
#            skipped) without a kubectl ($KUBECTL, else kubectl on PATH).
# Needs yamllint, promtool (prometheus), /usr/bin/python3 with PyYAML
# (yamllint's dependency): scripts/packages.txt.
set -uo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
cd "$root"
PY=/usr/bin/python3
failures=0
fail() { echo "FAIL: $*" >&2; failures=$((failures + 1)); }
pass() { echo "ok: $*"; }
need() { command -v "$1" >/dev/null || { fail "$1 is not installed (scripts/setup installs it)"; return 1; }; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

manifests() { find deploy -type f \( -name '*.yaml' -o -name '*.yml' \) | sort; }

# The metric names the server exports: every "motionedit_..." literal of
# server/metrics.cc (Name("...") of counters and gauges, hist("...") of the
# histograms), plus the histograms' _bucket, _sum and _count series.
exported_names() {
  local names hists h
  names=$(grep -o '"motionedit_[a-z0-9_]*"' server/metrics.cc | tr -d '"' | sort -u)
  hists=$(grep -o 'hist("motionedit_[a-z0-9_]*"' server/metrics.cc | sed 's/^hist("//; s/"$//' | sort -u)
  printf '%s\n' "$names"
  for h in $hists; do printf '%s_bucket\n%s_sum\n%s_count\n' "$h" "$h" "$h"; done
}

# check_names ALLOWED_FILE FILE...: every motionedit_ name in FILEs is allowed.
check_names() {
  local allowed=$1 bad=0 f n
  shift
  for f in "$@"; do
    for n in $(grep -o 'motionedit_[a-zA-Z0-9_]*' "$f" | sort -u); do
      if ! grep -qx "$n" "$allowed"; then
        echo "  $f: $n is not a metric server/metrics.cc exports" >&2
        bad=1
      fi
    done
  done
  return $bad
}

check_static() {
  # -- yamllint --
  if need yamllint; then
    if yamllint -s -c .yamllint .yamllint $(manifests); then pass "yamllint ($(manifests | wc -l) files)"
    else fail "yamllint"; fi
  fi

  # -- Prometheus rules and config --
  if need promtool; then
    if promtool check rules deploy/prometheus/alerts.yaml; then pass "promtool check rules"
    else fail "promtool check rules deploy/prometheus/alerts.yaml"; fi
    if (cd deploy/prometheus && promtool test rules alerts_test.yaml); then pass "promtool test rules"
    else fail "promtool test rules deploy/prometheus/alerts_test.yaml"; fi
    # The compose Prometheus sees alerts.yaml beside its config (a bind mount).
    mkdir -p "$tmp/prom"
    cp deploy/compose/prometheus.yml deploy/prometheus/alerts.yaml "$tmp/prom/"
    if promtool check config "$tmp/prom/prometheus.yml"; then pass "promtool check config (compose)"
    else fail "promtool check config deploy/compose/prometheus.yml"; fi
  fi

  # -- the Grafana dashboard: JSON, PromQL --
  local dash=deploy/compose/grafana/dashboards/motionedit.json
  if "$PY" -m json.tool "$dash" >/dev/null; then
    pass "dashboard JSON parses"
    # Each query as a recording rule, Grafana's variables substituted, so that
    # promtool parses the PromQL.
    "$PY" - "$dash" "$tmp/dashboard_rules.yaml" <<'EOF' || fail "dashboard queries could not be extracted"
import json, sys
dash = json.load(open(sys.argv[1]))
exprs = []
for p in dash["panels"]:
    for t in p.get("targets", []):
        exprs.append(t["expr"])
for v in dash.get("templating", {}).get("list", []):
    q = v["query"]["query"] if isinstance(v["query"], dict) else v["query"]
    if q.startswith("label_values("):  # label_values(SELECTOR, label)
        exprs.append(q[len("label_values("):q.rindex(",")])
if len(exprs) < 8:
    sys.exit("too few queries: %d" % len(exprs))
with open(sys.argv[2], "w") as f:
    f.write("groups:\n  - name: dashboard\n    rules:\n")
    for i, e in enumerate(exprs):
        e = e.replace("$__rate_interval", "1m").replace("$instance", ".*")
        f.write("      - record: dashboard_query_%d\n        expr: %s\n" % (i, json.dumps(e)))
EOF
    if command -v promtool >/dev/null && [ -s "$tmp/dashboard_rules.yaml" ]; then
      if promtool check rules "$tmp/dashboard_rules.yaml" >/dev/null; then pass "dashboard PromQL parses"
      else promtool check rules "$tmp/dashboard_rules.yaml"; fail "dashboard PromQL"; fi
    fi
  else
    fail "$dash is not valid JSON"
  fi

  # -- metric names --
  exported_names > "$tmp/exported"
  if [ "$(wc -l < "$tmp/exported")" -lt 20 ] || ! grep -qx motionedit_queued_requests "$tmp/exported" ||
     ! grep -qx motionedit_request_latency_seconds_bucket "$tmp/exported"; then
    fail "could not read the exported metric names from server/metrics.cc: $(tr '\n' ' ' < "$tmp/exported")"
  else
    local uses=("$dash" deploy/prometheus/alerts.yaml deploy/prometheus/alerts_test.yaml
                deploy/prometheus/adapter-values.yaml deploy/k8s/base/hpa.yaml deploy/compose/prometheus.yml)
    if check_names "$tmp/exported" "${uses[@]}"; then pass "metric names ($(wc -l < "$tmp/exported") exported)"
    else fail "unknown motionedit_ metric names"; fi
    # The checker itself catches a name the server does not export.
    echo 'rate(motionedit_requests_totl[5m])' > "$tmp/bogus"
    check_names "$tmp/exported" "$tmp/bogus" 2>/dev/null && fail "the name check accepted motionedit_requests_totl"
    # The dashboard shows what it is meant to.
    local m
    for m in motionedit_requests_total motionedit_request_latency_seconds_bucket motionedit_queued_requests \
             motionedit_batch_size_ motionedit_step_seconds_; do
      grep -q "$m" "$dash" || fail "the dashboard does not query $m"
    done
    grep -q 'histogram_quantile' "$dash" || fail "the dashboard has no latency percentiles"
    grep -q 'motionedit_queued_requests' deploy/k8s/base/hpa.yaml || fail "the HPA does not use motionedit_queued_requests"
    grep -q 'up{job="motionedit"} == 0' deploy/prometheus/alerts.yaml || fail "no server-down alert"
  fi

  # -- the Dockerfile installs scripts/packages.txt, not a copy --
  local df=Dockerfile marker='# --- dev-only ---' before=$failures
  grep -q "^COPY scripts/packages.txt " "$df" || fail "the Dockerfile does not COPY scripts/packages.txt"
  grep -q "^$marker" scripts/packages.txt || fail "scripts/packages.txt has no '$marker' line"
  grep -qF "/^$marker/,\$d" "$df" || fail "the Dockerfile does not stop at the '$marker' line"
  # No apt-get install in the Dockerfile names a package itself: every package
  # comes from the list (RUN lines joined, comments dropped).
  local named
  named=$(sed -e 's/^[[:space:]]*#.*//' "$df" | awk '{ if (sub(/\\$/, "")) { buf = buf $0 " " } else { print buf $0; buf = "" } }' |
          grep -o 'apt-get install[^;&|]*' | sed 's/^apt-get install//' | tr ' ' '\n' | grep -v '^-' | grep -v '^$' || true)
  [ -z "$named" ] || fail "the Dockerfile installs packages by name: $(echo $named)"
  grep -q 'xargs apt-get install' "$df" || fail "the Dockerfile does not install the list with xargs apt-get install"
  # What the build stage would install: the list up to the marker, as the Dockerfile reads it.
  local build_pkgs
  build_pkgs=$(sed -e "/^$marker/,\$d" -e 's/#.*//' -e '/^[[:space:]]*$/d' scripts/packages.txt)
  echo "$build_pkgs" | grep -qx libtorch-dev || fail "the build stage would not install libtorch-dev"
  echo "$build_pkgs" | grep -qxE 'yamllint|prometheus' && fail "the build stage would install dev-only packages"
  local want
  for want in '^FROM \$\{BASE_IMAGE\} AS build-base' '^ARG BASE_IMAGE=debian:12$' '^ARG RUNTIME_IMAGE=debian:12-slim$' \
              '^ARG VARIANT=cpu$' '^EXPOSE 50051 9464$' '^USER 10001' 'MOTIONEDIT_LISTEN=0\.0\.0\.0:50051' \
              'MOTIONEDIT_METRICS_LISTEN=0\.0\.0\.0:9464' \
              'MOTIONEDIT_MODEL=/opt/motionedit/share/motionedit/models/default' \
              'CMD motionedit health --server 127\.0\.0\.1:50051 --timeout 3' '^ENTRYPOINT ' \
              'DMOTIONEDIT_BUILD_TESTS=OFF -DMOTIONEDIT_BUILD_BENCHES=OFF' 'cmake --install build --prefix /opt/motionedit' \
              'DMOTIONEDIT_CUDA=ON' 'torch\.utils\.cmake_prefix_path'; do
    grep -qE -- "$want" "$df" || fail "the Dockerfile lacks /$want/"
  done
  [ -f .dockerignore ] && grep -qx 'build\*/' .dockerignore && grep -qx '\.git/' .dockerignore ||
    fail ".dockerignore does not leave out build*/ and .git/"
  # The runtime stage installs nothing with apt (its libraries come from the build stage).
  awk '/^FROM .* AS runtime/{r=1} r' "$df" | grep -q 'apt-get' && fail "the runtime stage runs apt-get"
  [ "$failures" = "$before" ] && pass "Dockerfile checks"

  # -- compose: bind-mount sources exist --
  "$PY" - deploy/compose/docker-compose.yaml <<'EOF' && pass "compose mounts exist" || fail "compose mounts"
import os, sys, yaml
path = sys.argv[1]
base = os.path.dirname(path)
c = yaml.safe_load(open(path))
bad = 0
for name, s in c["services"].items():
    for v in s.get("volumes", []):
        src = v.split(":")[0]
        if src.startswith(".") and not os.path.exists(os.path.join(base, src)):
            print("  %s: %s does not exist" % (name, src), file=sys.stderr)
            bad = 1
    if name == "motionedit" and s.get("stop_grace_period") != "45s":
        print("  motionedit: stop_grace_period should outlast the 30 s drain", file=sys.stderr)
        bad = 1
sys.exit(bad)
EOF

  # -- shell scripts --
  local s
  before=$failures
  for s in deploy/docker/collect-runtime.sh tests/deploy_checks.sh; do bash -n "$s" || fail "bash -n $s"; done
  sh -n deploy/docker/entrypoint.sh || fail "sh -n deploy/docker/entrypoint.sh"
  [ -x deploy/docker/entrypoint.sh ] && [ -x deploy/docker/collect-runtime.sh ] || fail "deploy/docker scripts not executable"
  [ "$failures" = "$before" ] && pass "shell syntax"
  return 0
}

check_kustomize() {
  local kubectl=${KUBECTL:-kubectl}
  if ! command -v "$kubectl" >/dev/null || ! "$kubectl" kustomize --help >/dev/null 2>&1; then
    echo "SKIP: no kubectl with 'kustomize' (Debian: kubernetes-client; docs/deploy.md)"
    return 77
  fi
  echo "kubectl: $("$kubectl" version --client 2>/dev/null | head -1)"
  local d out
  for d in base overlays/gpu; do
    out="$tmp/$(basename "$d").yaml"
    if "$kubectl" kustomize "deploy/k8s/$d" > "$out" 2> "$tmp/err"; then
      grep -v "^# Warning: '\(bases\|patchesStrategicMerge\)' is deprecated" "$tmp/err" >&2
      pass "kubectl kustomize deploy/k8s/$d"
    else
      cat "$tmp/err" >&2
      fail "kubectl kustomize deploy/k8s/$d"
    fi
  done
  [ -s "$tmp/base.yaml" ] && [ -s "$tmp/gpu.yaml" ] || return 0
  "$PY" - "$tmp/base.yaml" "$tmp/gpu.yaml" <<'EOF' && pass "rendered manifests" || fail "rendered manifests"
import re, sys, yaml

def load(path):
    docs = [d for d in yaml.safe_load_all(open(path)) if d]
    return {(d["kind"], d["metadata"]["name"]): d for d in docs}

def seconds(v):
    m = re.fullmatch(r"(\d+)s", v)
    if not m:
        raise SystemExit("MOTIONEDIT_DRAIN_TIMEOUT=%r: expected <N>s" % v)
    return int(m.group(1))

errors = []
def check(cond, what):
    if not cond:
        errors.append(what)

for variant, path in (("base", sys.argv[1]), ("gpu", sys.argv[2])):
    r = load(path)
    kinds = sorted(k for k, _ in r)
    for kind in ("ConfigMap", "Deployment", "HorizontalPodAutoscaler", "PodDisruptionBudget", "Service",
                 "ServiceMonitor"):
        check(kind in kinds, "%s: no %s" % (variant, kind))
    dep = r[("Deployment", "motionedit")]
    spec = dep["spec"]["template"]["spec"]
    c = spec["containers"][0]
    ports = {p["name"]: p["containerPort"] for p in c["ports"]}
    check(ports == {"grpc": 50051, "metrics": 9464}, "%s: container ports %s" % (variant, ports))
    for probe in ("readinessProbe", "livenessProbe", "startupProbe"):
        check(c.get(probe, {}).get("grpc", {}).get("port") == 50051, "%s: %s is not a gRPC probe on 50051" % (variant, probe))
    cm_name = c["envFrom"][0]["configMapRef"]["name"]
    cms = [d for (k, n), d in r.items() if k == "ConfigMap" and n == cm_name]
    check(len(cms) == 1, "%s: the envFrom ConfigMap %s is not rendered" % (variant, cm_name))
    env = cms[0]["data"] if cms else {}
    check(all(k.startswith("MOTIONEDIT_") for k in env), "%s: ConfigMap keys %s" % (variant, list(env)))
    drain = seconds(env.get("MOTIONEDIT_DRAIN_TIMEOUT", "30s"))
    pre = c["lifecycle"]["preStop"]["exec"]["command"]
    pre_s = int(pre[1]) if pre[0] == "sleep" else 0
    grace = spec["terminationGracePeriodSeconds"]
    # preStop, then the drain, then up to 5 s of gRPC shutdown (server/main.cc).
    check(grace > pre_s + drain + 5, "%s: grace %ss <= preStop %ss + drain %ss + 5 s" % (variant, grace, pre_s, drain))
    check(spec["securityContext"].get("runAsNonRoot") is True, "%s: not runAsNonRoot" % variant)
    check(c["securityContext"].get("allowPrivilegeEscalation") is False, "%s: allowPrivilegeEscalation" % variant)
    headless = r.get(("Service", "motionedit-headless"))
    check(headless is not None and headless["spec"].get("clusterIP") == "None", "%s: no headless Service" % variant)
    svc = r.get(("Service", "motionedit"))
    check(svc is not None and svc["spec"].get("type", "ClusterIP") == "ClusterIP", "%s: no ClusterIP Service" % variant)
    sm = r[("ServiceMonitor", "motionedit")]
    check(sm["spec"]["endpoints"][0]["port"] == "metrics", "%s: ServiceMonitor port" % variant)
    sel = sm["spec"]["selector"]["matchLabels"]
    scraped = [n for (k, n), d in r.items()
               if k == "Service" and all(d["metadata"].get("labels", {}).get(a) == b for a, b in sel.items())]
    check(scraped == ["motionedit"], "%s: the ServiceMonitor selects %s (want the ClusterIP Service only)" % (variant, scraped))
    hpa = r[("HorizontalPodAutoscaler", "motionedit")]
    check(hpa["apiVersion"] == "autoscaling/v2", "%s: HPA %s" % (variant, hpa["apiVersion"]))
    m = hpa["spec"]["metrics"][0]
    check(m["type"] == "Pods" and m["pods"]["metric"]["name"] == "motionedit_queued_requests", "%s: HPA metric" % variant)
    check(hpa["spec"]["scaleTargetRef"]["name"] == "motionedit", "%s: HPA target" % variant)
    pdb = r[("PodDisruptionBudget", "motionedit")]
    check(pdb["spec"]["selector"]["matchLabels"] == dep["spec"]["selector"]["matchLabels"], "%s: PDB selector" % variant)
    check(hpa["spec"]["minReplicas"] > pdb["spec"].get("minAvailable", 0), "%s: the PDB would block every eviction" % variant)
    gpu = c["resources"].get("limits", {}).get("nvidia.com/gpu")
    if variant == "base":
        check(gpu is None and env.get("MOTIONEDIT_DEVICE") == "cpu", "base: GPU settings in the CPU base")
        check(c["image"].endswith(":cpu"), "base: image %s" % c["image"])
    else:
        check(gpu == 1, "gpu: nvidia.com/gpu limit %r" % gpu)
        check(env.get("MOTIONEDIT_DEVICE") == "cuda", "gpu: MOTIONEDIT_DEVICE=%r" % env.get("MOTIONEDIT_DEVICE"))
        check(c["image"].endswith(":cuda"), "gpu: image %s" % c["image"])
        check(spec.get("nodeSelector") and spec.get("tolerations"), "gpu: no node selector / toleration")
for e in errors:
    print("  " + e, file=sys.stderr)
sys.exit(1 if errors else 0)
EOF
  return 0
}

checks=("$@")
[ ${#checks[@]} -gt 0 ] || checks=(static kustomize)
skipped=0
for c in "${checks[@]}"; do
  case $c in
    static) check_static ;;
    kustomize) check_kustomize; [ $? = 77 ] && skipped=1 ;;
    *) echo "usage: $0 [static] [kustomize]" >&2; exit 2 ;;
  esac
done
if [ "$failures" -gt 0 ]; then
  echo "deploy_checks: $failures check(s) failed" >&2
  exit 1
fi
[ "$skipped" = 1 ] && [ ${#checks[@]} = 1 ] && exit 77
echo "deploy_checks: all passed"
