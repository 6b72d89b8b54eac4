// A DDS Security keystore (DESIGN.md, "Security"): the files the builtin plugins of the OMG DDS
// Security specification 1.1 read (PKI-DH authentication, Access-Permissions access control),
// made and checked with the OpenSSL library. Pure file generation: no DDS in here. The DDS layer
// (nodes/dds/participant.cpp) points a participant's properties at these files; the launcher and
// `corvus security` decide what each node may publish and subscribe (nodes/launch/security_roles).
//
//   DIR/ca/identity_ca.cert.pem      identity CA (self-signed, ECDSA P-256 / SHA-256)
//   DIR/ca/identity_ca.key.pem
//   DIR/ca/permissions_ca.cert.pem   permissions CA (self-signed), signs the two documents below
//   DIR/ca/permissions_ca.key.pem
//   DIR/governance.xml               the domain rule (spec 9.4.1.2), and governance.p7s, the same
//   DIR/governance.p7s                 text signed by the permissions CA (S/MIME, detached)
//   DIR/enclaves/NODE/key.pem        the node's private key (0600)
//   DIR/enclaves/NODE/cert.pem       its identity certificate, subject CN=NODE, by the identity CA
//   DIR/enclaves/NODE/permissions.xml  its grant (spec 9.4.1.3), and permissions.p7s, signed
//   DIR/enclaves/NODE/permissions.p7s
//
// The governance document denies unauthenticated participants, turns on join, read and write
// access control, and asks for ENCRYPT on discovery, liveliness, RTPS messages, metadata and data
// of every topic.
#pragma once

#include <chrono>
#include <filesystem>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace corvus::security {

/// One line naming the file (and what is wrong with it).
class SecurityError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

using Seconds = std::chrono::sys_seconds;

struct Validity {
  Seconds not_before;
  Seconds not_after;
};

/// Validity from `not_before` (default: now, less 5 minutes of clock skew) for `days` days.
Validity validity_for_days(int days, std::optional<Seconds> not_before = std::nullopt);

/// The DDS domain ids a governance or grant covers (inclusive).
struct DomainRange {
  int min = 0;
  int max = 232;
};

/// Where each file of a keystore is.
class KeystorePaths {
 public:
  explicit KeystorePaths(std::filesystem::path root);
  const std::filesystem::path& root() const { return root_; }
  std::filesystem::path identity_ca_cert() const { return root_ / "ca/identity_ca.cert.pem"; }
  std::filesystem::path identity_ca_key() const { return root_ / "ca/identity_ca.key.pem"; }
  std::filesystem::path permissions_ca_cert() const { return root_ / "ca/permissions_ca.cert.pem"; }
  std::filesystem::path permissions_ca_key() const { return root_ / "ca/permissions_ca.key.pem"; }
  std::filesystem::path governance_xml() const { return root_ / "governance.xml"; }
  std::filesystem::path governance() const { return root_ / "governance.p7s"; }
  std::filesystem::path enclave(std::string_view node) const;
  std::filesystem::path cert(std::string_view node) const { return enclave(node) / "cert.pem"; }
  std::filesystem::path key(std::string_view node) const { return enclave(node) / "key.pem"; }
  /// The grant of `node`; with a `variant` (the launcher's: the scenario flown), one of several
  /// grants of the same identity, permissions.<variant>.xml and .p7s.
  std::filesystem::path permissions_xml(std::string_view node, std::string_view variant = {}) const;
  std::filesystem::path permissions(std::string_view node, std::string_view variant = {}) const;

 private:
  std::filesystem::path root_;  // absolute
};

/// What a node may do: DDS topic names (wire names, e.g. "rt/sim/clock").
struct Rights {
  std::vector<std::string> publish;
  std::vector<std::string> subscribe;
};

/// "CN=<node>": the subject of a node's certificate and of its grant.
std::string subject_name(std::string_view node);

/// Why `node` cannot name an enclave (empty, or other than letters, digits, '_', '-'), or nullopt.
std::optional<std::string> node_name_problem(std::string_view node);

/// The governance document (spec 9.4.1.2, in the element order of its schema).
std::string governance_xml(DomainRange domains);

/// The permissions document of one grant (spec 9.4.1.3): allow `rights` on `domains` within
/// `validity`, deny everything else.
std::string permissions_xml(std::string_view node, const Rights& rights, DomainRange domains,
                            const Validity& validity);

/// `text` signed by the certificate and key in the two PEM files: S/MIME multipart/signed,
/// detached, text mode (as `openssl smime -sign -text`). Throws SecurityError naming a file.
std::string smime_sign(const std::string& text, const std::filesystem::path& cert_pem,
                       const std::filesystem::path& key_pem);

/// The signed text of an S/MIME file if its signature verifies against the CA certificate, else
/// throws SecurityError naming the file.
std::string smime_verified_text(const std::filesystem::path& signed_file,
                                const std::filesystem::path& ca_cert_pem);

struct KeystoreOptions {
  Validity validity = validity_for_days(3650);  ///< of both CAs
  DomainRange domains;                          ///< of the governance document
};

/// True if `dir` holds both CAs and the signed governance document.
bool is_keystore(const std::filesystem::path& dir);

/// Creates a keystore in `dir` (created if missing). Refuses a directory that holds one already.
/// Every file is written whole (temporary file, then rename).
void create_keystore(const std::filesystem::path& dir, const KeystoreOptions& options = {});

struct EnclaveOptions {
  Rights rights;
  Validity validity = validity_for_days(365);  ///< of the certificate and the grant
  DomainRange domains;
  /// Keep a key and certificate that check (enclave_problem), rewriting only the permissions
  /// (the launcher's case: a node's rights follow the scenario it flies).
  bool keep_identity = false;
  /// Writes the grant as permissions.<variant>.p7s (KeystorePaths::permissions); empty: the
  /// enclave's own permissions.p7s.
  std::string variant;
};

/// Creates (or replaces) the enclave of `node` in the keystore `dir`: a fresh key and a
/// certificate from the identity CA (unless keep_identity and they check), then the permissions
/// documents signed by the permissions CA. Throws SecurityError naming the file.
void create_enclave(const std::filesystem::path& dir, std::string_view node,
                    const EnclaveOptions& options);

/// Why the participant `node` could not start from keystore `dir`, as one line naming the file
/// and what is wrong (missing, unreadable, not yet valid, expired, not signed by its CA, key not
/// the certificate's, grant for another subject or out of date), or nullopt if every file checks.
/// `permissions`: the signed grant to check (default: the enclave's permissions.p7s).
std::optional<std::string> enclave_problem(const std::filesystem::path& dir, std::string_view node,
                                           const std::filesystem::path& permissions = {});

}  // namespace corvus::security
