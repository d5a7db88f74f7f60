#!/usr/bin/env bash
# make-pki.sh: the PKI of a secure doblab deployment (DDS Security, docs/design.md §10, docs/security.md).
#
#   scripts/make-pki.sh DIR [--nodes NAME[:ROLE],...] [--days N]
#                           [--start YYYYMMDDHHMMSSZ] [--end YYYYMMDDHHMMSSZ] [--ca-name TEXT]
#
# Makes in DIR, with openssl only:
#   ca.cert.pem, ca.key.pem        the CA (ECDSA P-256, self-signed): identity CA and permissions
#                                  CA at once. Keep ca.key.pem off the nodes' hosts.
#   NAME.cert.pem, NAME.key.pem    one identity per node (ECDSA P-256), subject O=doblab,CN=NAME
#   governance.xml, governance.p7s the domain rules (discovery and liveliness protected, every
#                                  doblab/* topic access-controlled and encrypted), S/MIME-signed
#   NAME.permissions.xml, .p7s     the node's grant (its role's topics and partitions), signed
# NAME is [a-z0-9_-]; ROLE is plant | controller | monitor | launcher and defaults to NAME
# (so --nodes plant,controller,monitor,launcher, the default). doblab finds a node's files by its
# role: <pki_dir>/<role>.cert.pem etc.
#
# Idempotent: existing keys, certificates and XML are kept; a .p7s is (re)signed only when it is
# missing or does not verify against the CA with exactly the XML's content, so editing an XML and
# running the script again re-signs just that file. A second run with nothing to do says so.
# A foreign CA (for tests, or to see a rejection): run the script on another DIR.
# --start/--end (openssl ca dates) set a new certificate's validity instead of --days (default
# 3650), e.g. an already expired certificate for a test.
set -euo pipefail
umask 077

usage() {
  sed -n '4,5p' "$0" | sed 's/^# *//' >&2
  exit 2
}
die() {
  echo "make-pki: $*" >&2
  exit 2
}

[ $# -ge 1 ] || usage
DIR=$1
shift
case "$DIR" in -*) usage ;; esac
NODES="plant,controller,monitor,launcher"
DAYS=3650
START=""
END=""
CA_NAME="doblab CA"
while [ $# -gt 0 ]; do
  [ $# -ge 2 ] || die "$1: expected a value"
  case "$1" in
    --nodes) NODES=$2 ;;
    --days) DAYS=$2 ;;
    --start) START=$2 ;;
    --end) END=$2 ;;
    --ca-name) CA_NAME=$2 ;;
    *) die "unknown option '$1'" ;;
  esac
  shift 2
done
[[ "$DAYS" =~ ^[1-9][0-9]{0,4}$ ]] || die "--days: expected a whole number of days in [1, 99999], got '$DAYS'"
for d in "$START" "$END"; do
  [ -z "$d" ] || [[ "$d" =~ ^[0-9]{14}Z$ ]] || die "--start/--end: expected YYYYMMDDHHMMSSZ, got '$d'"
done
{ [ -n "$START" ] && [ -n "$END" ]; } || { [ -z "$START" ] && [ -z "$END" ]; } || die "--start and --end go together"
[[ "$CA_NAME" =~ ^[A-Za-z0-9\ ._-]{1,64}$ ]] || die "--ca-name: expected 1 to 64 of [A-Za-z0-9 ._-], got '$CA_NAME'"
command -v openssl >/dev/null || die "openssl not found (apt-get install openssl)"

# Node names and roles, validated before anything is written.
names=()
roles=()
IFS=',' read -r -a specs <<<"$NODES"
[ ${#specs[@]} -gt 0 ] || die "--nodes: expected NAME[:ROLE],..."
for spec in "${specs[@]}"; do
  name=${spec%%:*}
  role=$name
  [ "$spec" = "$name" ] || role=${spec#*:}
  [[ "$name" =~ ^[a-z0-9_-]{1,64}$ ]] || die "--nodes: node name '$name': expected 1 to 64 of [a-z0-9_-]"
  case "$role" in
    plant | controller | monitor | launcher) ;;
    *) die "--nodes: node '$name': role '$role' is not one of plant, controller, monitor, launcher (write NAME:ROLE)" ;;
  esac
  for n in "${names[@]+"${names[@]}"}"; do
    [ "$n" != "$name" ] || die "--nodes: node '$name' given twice"
  done
  names+=("$name")
  roles+=("$role")
done

mkdir -p -- "$DIR"
[ -d "$DIR" ] && [ -w "$DIR" ] || die "$DIR: not a writable directory"
changed=0
say() {
  echo "make-pki: $*"
  changed=1
}

CA_CERT=$DIR/ca.cert.pem
CA_KEY=$DIR/ca.key.pem
CA_DB=$DIR/.ca  # openssl ca's database (serials, index) and configuration

new_key() {  # ECDSA P-256
  openssl genpkey -algorithm EC -pkeyopt ec_paramgen_curve:P-256 -out "$1" 2>/dev/null
}

# ---- CA ----
if [ ! -e "$CA_CERT" ] || [ ! -e "$CA_KEY" ]; then
  [ ! -e "$CA_CERT" ] && [ ! -e "$CA_KEY" ] || die "$DIR has only one of ca.cert.pem and ca.key.pem; remove it to make a new CA"
  new_key "$CA_KEY"
  openssl req -x509 -new -key "$CA_KEY" -sha256 -days "$DAYS" -subj "/O=doblab/CN=$CA_NAME" \
    -addext "basicConstraints=critical,CA:TRUE" -addext "keyUsage=critical,keyCertSign,cRLSign,digitalSignature" \
    -out "$CA_CERT"
  chmod 644 "$CA_CERT"
  say "made the CA $CA_CERT ($(openssl x509 -in "$CA_CERT" -noout -subject -nameopt RFC2253))"
fi
openssl x509 -in "$CA_CERT" -noout >/dev/null 2>&1 || die "$CA_CERT: not a PEM certificate"

mkdir -p -- "$CA_DB"
if [ ! -e "$CA_DB/ca.cnf" ]; then
  : >"$CA_DB/index.txt"
  echo "unique_subject = no" >"$CA_DB/index.txt.attr"
  openssl rand -hex 8 >"$CA_DB/serial"
  cat >"$CA_DB/ca.cnf" <<'EOF'
# openssl ca configuration of make-pki.sh (paths relative to the working directory it sets)
[ ca ]
default_ca = doblab_ca
[ doblab_ca ]
dir = .
database = $dir/index.txt
serial = $dir/serial
new_certs_dir = $dir
default_md = sha256
policy = any
email_in_dn = no
copy_extensions = none
unique_subject = no
x509_extensions = node_ext
[ any ]
organizationName = supplied
commonName = supplied
[ node_ext ]
basicConstraints = critical,CA:FALSE
keyUsage = critical,digitalSignature,keyAgreement
subjectKeyIdentifier = hash
authorityKeyIdentifier = keyid
EOF
fi

subject_of() {  # exactly as DDS Security compares it (RFC 2253)
  openssl x509 -in "$1" -noout -subject -nameopt RFC2253 | sed 's/^subject=//'
}

# ---- node identities ----
for i in "${!names[@]}"; do
  name=${names[$i]}
  key=$DIR/$name.key.pem
  cert=$DIR/$name.cert.pem
  if [ ! -e "$key" ]; then
    [ ! -e "$cert" ] || die "$cert exists without its key $key; remove it to make a new identity"
    new_key "$key"
    say "made the key $key"
  fi
  if [ ! -e "$cert" ]; then
    csr=$CA_DB/$name.csr
    openssl req -new -key "$key" -subj "/O=doblab/CN=$name" -out "$csr"
    dates=(-days "$DAYS")
    [ -z "$START" ] || dates=(-startdate "$START" -enddate "$END")
    abs_csr=$(cd "$CA_DB" && pwd)/$name.csr
    abs_cert=$(cd "$DIR" && pwd)/$name.cert.pem
    abs_ca_cert=$(cd "$DIR" && pwd)/ca.cert.pem
    abs_ca_key=$(cd "$DIR" && pwd)/ca.key.pem
    (cd "$CA_DB" && openssl ca -batch -notext -config ca.cnf -cert "$abs_ca_cert" -keyfile "$abs_ca_key" \
      "${dates[@]}" -in "$abs_csr" -out "$abs_cert" 2>/dev/null) || die "openssl ca could not sign $cert"
    rm -f -- "$csr"
    chmod 644 "$cert"
    say "made the certificate $cert ($(subject_of "$cert"), $(openssl x509 -in "$cert" -noout -enddate))"
  fi
  openssl verify -no_check_time -CAfile "$CA_CERT" "$cert" >/dev/null 2>&1 ||
    die "$cert is not signed by $CA_CERT; remove it (and $key) to make a new identity"
done

# ---- governance and permissions (XML made once; edit it and run again to re-sign) ----
# A day back: Fast DDS reads these dates as local time (mktime), so a host west of UTC must not
# see a grant that starts in its future.
NOW=$(date -u -d "-1 day" +%Y-%m-%dT%H:%M:%S)
UNTIL=$(date -u -d "+$DAYS days" +%Y-%m-%dT%H:%M:%S)

write_governance() {
  cat <<'EOF'
<?xml version="1.0" encoding="UTF-8"?>
<!-- doblab governance (make-pki.sh): only authenticated participants join; discovery and
     liveliness are encrypted; every doblab/* topic is access-controlled (read and write), its
     payload encrypted (AES-GCM) and its submessages signed (GMAC). Topics not listed here cannot
     be created by a secure participant at all. -->
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
     xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-Security/20170801/omg_shared_ca_governance.xsd">
  <domain_access_rules>
    <domain_rule>
      <domains>
        <id_range><min>0</min><max>232</max></id_range>
      </domains>
      <allow_unauthenticated_participants>false</allow_unauthenticated_participants>
      <enable_join_access_control>true</enable_join_access_control>
      <discovery_protection_kind>ENCRYPT</discovery_protection_kind>
      <liveliness_protection_kind>ENCRYPT</liveliness_protection_kind>
      <rtps_protection_kind>NONE</rtps_protection_kind>
      <topic_access_rules>
        <topic_rule>
          <topic_expression>doblab/*</topic_expression>
          <enable_discovery_protection>true</enable_discovery_protection>
          <enable_liveliness_protection>true</enable_liveliness_protection>
          <enable_read_access_control>true</enable_read_access_control>
          <enable_write_access_control>true</enable_write_access_control>
          <metadata_protection_kind>SIGN</metadata_protection_kind>
          <data_protection_kind>ENCRYPT</data_protection_kind>
        </topic_rule>
      </topic_access_rules>
    </domain_rule>
  </domain_access_rules>
</dds>
EOF
}

# topics_xml TOPIC... : a <topics> element
topics_xml() {
  echo "          <topics>"
  for t in "$@"; do echo "            <topic>doblab/$t</topic>"; done
  echo "          </topics>"
}

# A role's grant (docs/design.md §10). Two allow rules: the session topic lives in the default
# partition, every loop, record and progress topic in the session's partition doblab.<run id>.
write_permissions() {  # name role subject
  local pub_session="" sub_session="" pub="" sub=""
  case "$2" in
    plant) pub_session="session"; pub="state telemetry event progress"; sub="command event" ;;  # event: the launcher's fault_done
    controller) sub_session="session"; pub="command controller_status event checkpoint"; sub="state event" ;;  # checkpoint: warm restarts
    monitor) sub_session="session"; pub="event"; sub="state command telemetry controller_status event progress" ;;  # event: fault_ready before its kill
    launcher) sub_session="session"; pub="event"; sub="event checkpoint progress" ;;  # progress: also `doblab runs`
  esac
  cat <<EOF
<?xml version="1.0" encoding="UTF-8"?>
<!-- doblab permissions of node '$1' (role $2), made by make-pki.sh -->
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
     xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-Security/20170801/omg_shared_ca_permissions.xsd">
  <permissions>
    <grant name="doblab_$1">
      <subject_name>$3</subject_name>
      <validity>
        <not_before>$NOW</not_before>
        <not_after>$UNTIL</not_after>
      </validity>
      <allow_rule>
        <domains><id_range><min>0</min><max>232</max></id_range></domains>
EOF
  if [ -n "$pub_session" ]; then
    echo "        <publish>"
    # shellcheck disable=SC2086
    topics_xml $pub_session
    echo "        </publish>"
  fi
  if [ -n "$sub_session" ]; then
    echo "        <subscribe>"
    # shellcheck disable=SC2086
    topics_xml $sub_session
    echo "        </subscribe>"
  fi
  cat <<EOF
      </allow_rule>
      <allow_rule>
        <domains><id_range><min>0</min><max>232</max></id_range></domains>
EOF
  if [ -n "$pub" ]; then
    echo "        <publish>"
    # shellcheck disable=SC2086
    topics_xml $pub
    echo "          <partitions><partition>doblab.*</partition></partitions>"
    echo "        </publish>"
  fi
  if [ -n "$sub" ]; then
    echo "        <subscribe>"
    # shellcheck disable=SC2086
    topics_xml $sub
    echo "          <partitions><partition>doblab.*</partition></partitions>"
    echo "        </subscribe>"
  fi
  cat <<EOF
      </allow_rule>
      <default>DENY</default>
    </grant>
  </permissions>
</dds>
EOF
}

# sign XML P7S: S/MIME (text mode) by the CA, unless P7S already verifies with exactly XML's content.
sign() {
  local xml=$1 p7s=$2 content
  if [ -e "$p7s" ]; then
    content=$(mktemp)
    if openssl smime -verify -text -in "$p7s" -CAfile "$CA_CERT" -out "$content" 2>/dev/null &&
      cmp -s <(tr -d '\r' <"$content") <(tr -d '\r' <"$xml"); then
      rm -f -- "$content"
      return 0
    fi
    rm -f -- "$content"
  fi
  openssl smime -sign -text -in "$xml" -signer "$CA_CERT" -inkey "$CA_KEY" -out "$p7s.tmp"
  chmod 644 "$p7s.tmp"
  mv -f -- "$p7s.tmp" "$p7s"
  say "signed $p7s"
}

if [ ! -e "$DIR/governance.xml" ]; then
  write_governance >"$DIR/governance.xml"
  chmod 644 "$DIR/governance.xml"
  say "wrote $DIR/governance.xml"
fi
sign "$DIR/governance.xml" "$DIR/governance.p7s"

for i in "${!names[@]}"; do
  name=${names[$i]}
  xml=$DIR/$name.permissions.xml
  if [ ! -e "$xml" ]; then
    write_permissions "$name" "${roles[$i]}" "$(subject_of "$DIR/$name.cert.pem")" >"$xml"
    chmod 644 "$xml"
    say "wrote $xml (role ${roles[$i]})"
  fi
  sign "$xml" "$DIR/$name.permissions.p7s"
done

if [ "$changed" -eq 0 ]; then
  echo "make-pki: $DIR is up to date (nothing changed)"
fi
