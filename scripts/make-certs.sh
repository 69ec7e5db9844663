#!/usr/bin/env bash
# Creates the deployment's PKI for edgegrasp-server with the openssl CLI:
#   OUT/ca.crt, OUT/ca.key              the deployment CA (trusted by server and devices)
#   OUT/server.crt, OUT/server.key      the server (SAN: DNS:localhost, IP:127.0.0.1, plus --host)
#   OUT/devices/ID.crt, ID.key          one client certificate per device; identity = subject CN = ID
#   OUT/allowlist.txt                   the device ids, one per line (the server's --allowlist)
#   OUT/other-ca/...                    with --other-ca: a second, untrusted CA and a device cert
#                                       signed by it (negative tests: same CN, wrong issuer)
# Usage: make-certs.sh OUT_DIR [--host NAME] [--other-ca] [--days N] DEVICE_ID...
# Keys are ECDSA P-256 (fast to make, TLS 1.3 signature scheme ecdsa_secp256r1_sha256).
set -euo pipefail

usage() { echo "usage: $0 OUT_DIR [--host NAME] [--other-ca] [--days N] DEVICE_ID..." >&2; exit 2; }
[[ $# -ge 1 ]] || usage
out=$1; shift
host=""; other_ca=0; days=825; devices=()
while [[ $# -gt 0 ]]; do
  case $1 in
    --host) host=$2; shift 2 ;;
    --other-ca) other_ca=1; shift ;;
    --days) days=$2; shift 2 ;;
    -*) usage ;;
    *) devices+=("$1"); shift ;;
  esac
done
for id in "${devices[@]}"; do
  # The id becomes a CN and a file name: keep it to the characters HELLO's device id allows.
  [[ $id =~ ^[A-Za-z0-9._-]{1,64}$ ]] || { echo "bad device id: $id" >&2; exit 2; }
done

mkdir -p "$out/devices"
umask 077

make_ca() { # dir cn
  openssl ecparam -name prime256v1 -genkey -noout -out "$1/ca.key" 2>/dev/null
  openssl req -x509 -new -key "$1/ca.key" -sha256 -days "$days" -subj "/O=edgegrasp/CN=$2" \
    -addext "basicConstraints=critical,CA:TRUE" -addext "keyUsage=critical,keyCertSign,cRLSign" \
    -out "$1/ca.crt"
}
make_leaf() { # ca_dir out_prefix cn ext_usage san
  local ext; ext=$(mktemp)
  {
    echo "basicConstraints=critical,CA:FALSE"
    echo "keyUsage=critical,digitalSignature"
    echo "extendedKeyUsage=$4"
    [[ -n $5 ]] && echo "subjectAltName=$5"
  } >"$ext"
  openssl ecparam -name prime256v1 -genkey -noout -out "$2.key" 2>/dev/null
  openssl req -new -key "$2.key" -subj "/O=edgegrasp/CN=$3" -out "$2.csr"
  openssl x509 -req -in "$2.csr" -CA "$1/ca.crt" -CAkey "$1/ca.key" -CAcreateserial -sha256 \
    -days "$days" -extfile "$ext" -out "$2.crt" 2>/dev/null
  rm -f "$2.csr" "$ext"
}

[[ -f $out/ca.key ]] || make_ca "$out" "edgegrasp deployment CA"
san="DNS:localhost,IP:127.0.0.1"
[[ -n $host ]] && san="$san,DNS:$host"
make_leaf "$out" "$out/server" "${host:-localhost}" serverAuth "$san"
: >"$out/allowlist.txt"
for id in "${devices[@]}"; do
  make_leaf "$out" "$out/devices/$id" "$id" clientAuth ""
  echo "$id" >>"$out/allowlist.txt"
done
if [[ $other_ca -eq 1 ]]; then
  mkdir -p "$out/other-ca"
  [[ -f $out/other-ca/ca.key ]] || make_ca "$out/other-ca" "some other CA"
  for id in "${devices[@]}"; do make_leaf "$out/other-ca" "$out/other-ca/$id" "$id" clientAuth ""; done
fi
chmod 644 "$out"/*.crt "$out"/devices/*.crt "$out/allowlist.txt" 2>/dev/null || true
echo "certificates in $out"
