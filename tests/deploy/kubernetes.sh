#!/usr/bin/env bash
# deploy/kubernetes*.yaml against the Kubernetes API schemas (npm kubernetes-models, pinned in
# deploy/validate/package-lock.json; `npm ci --prefix deploy/validate` installs it), plus broken
# copies that must be rejected.
set -uo pipefail
here=$(cd "$(dirname "$0")" && pwd); src=$(cd "$here/../.." && pwd)
source "$here/lib.sh"
v=$src/deploy/validate
validate() { node "$v/validate.mjs" "$@"; }
if [ ! -d "$v/node_modules/kubernetes-models" ]; then
  check kubernetes-validator-installed false
  summary; exit
fi
tmp=$(mktemp -d /tmp/edgegrasp-k8s.XXXXXX); trap 'rm -rf "$tmp"' EXIT
for f in kubernetes.yaml kubernetes-gpu.yaml; do
  check "kubernetes-valid-${f%.yaml}" validate "$src/deploy/$f"
done
# broken NAME SED-EXPRESSION: a copy of kubernetes.yaml edited by SED must fail validation.
broken() {
  local name=$1 expr=$2 f="$tmp/$1.yaml"
  sed -e "$expr" "$src/deploy/kubernetes.yaml" >"$f"
  if cmp -s "$f" "$src/deploy/kubernetes.yaml"; then echo "the edit changed nothing"; return 1; fi
  expect_fail validate "$f"
}
check kubernetes-rejects-string-replicas broken replicas 's/replicas: 2/replicas: "two"/'
check kubernetes-rejects-string-port broken port 's/containerPort: 7443/containerPort: "seventy"/'
check kubernetes-rejects-no-containers broken containers 's/^      containers:/      initContainers:/'
check kubernetes-rejects-unknown-kind broken kind 's/^kind: Service$/kind: Servce/'
check kubernetes-rejects-bad-quantity broken quantity 's/memory: 4Gi}/memory: "4 GB"}/'
check kubernetes-rejects-hpa-without-target broken hpa 's/name: cpu$/name: memory/'
check kubernetes-rejects-probe-on-robots-port broken probe 's/path: \/readyz, port: probes/path: \/readyz, port: robots/'
check kubernetes-rejects-yaml-error broken yaml 's/^  replicas: 2/  replicas: [2/'
summary
