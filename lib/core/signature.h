// Model signatures and revocation (issue 8). DDS Security protects one hop; a signature proves who
// made a model also after a third robot relayed it. The owner signs the envelope's header fields and
// checksum with its key from the team PKI (config/security/make-team.sh: ECDSA P-256, which Cyclone's
// DDS Security plugins accept too; Ed25519 keys work as well); the envelope carries the signature and
// the owner's certificate, so a receiver needs only the team CA. The CA signs revocation lists.
#pragma once

#include <cstdint>
#include <memory>
#include <mutex>
#include <set>
#include <string>
#include <vector>

#include "core/model.h"
#include "core/status.h"

namespace rmx::core {

// Signs envelopes as one robot. Thread-safe after Load.
class ModelSigner {
 public:
  // Loads the robot's certificate and private key (PEM files). kIo when a file cannot be read,
  // kInvalidArgument when they do not parse or the key does not belong to the certificate.
  static Result<std::unique_ptr<ModelSigner>> Load(const std::string& cert_pem_path, const std::string& key_pem_path);
  ~ModelSigner();
  // The certificate's common name: the robot id it may sign for.
  const std::string& subject() const { return subject_; }
  // Sets wire.signature (CBOR {"cert": DER, "sig": bytes}) over the header fields and the checksum,
  // so call it after Seal(). kInvalidArgument when wire.owner is not the certificate's subject.
  Status Sign(WireModel& wire) const;
  // Signs arbitrary bytes (revocation lists); kInternal when OpenSSL fails.
  Result<Bytes> SignBytes(const Bytes& message) const;

 private:
  ModelSigner() = default;
  void* key_ = nullptr;  // EVP_PKEY*
  Bytes cert_der_;
  std::string subject_;
};

// Why a signed envelope was refused; the names are the drop counters' reasons (models_dropped/<name>).
enum class SignatureVerdict { kOk, kUnsigned, kBadCertificate, kWrongSigner, kBadSignature, kRevoked };
const char* VerdictName(SignatureVerdict v);

// A revocation list: the robots whose certificates the team CA withdrew. `serial` grows with every
// list the CA issues; a daemon keeps the highest one it verified.
struct RevocationList {
  uint64_t serial = 0;
  int64_t issued_ms = 0;
  std::set<std::string> revoked;  // robot ids (certificate subjects)
};

// What a robot trusts: the team CA, and the latest revocation list it signed. Thread-safe.
class TeamTrust {
 public:
  // Loads the team CA certificate (PEM). kIo / kInvalidArgument.
  static Result<std::unique_ptr<TeamTrust>> Load(const std::string& ca_pem_path);
  ~TeamTrust();

  // Verifies before anything is decoded: a signature is present, its certificate was issued by the
  // team CA and is valid now, its subject is wire.owner and not revoked, and the signature over the
  // header fields and checksum holds. `detail` (optional) gets a one-line reason.
  SignatureVerdict VerifyModel(const WireModel& wire, std::string* detail = nullptr) const;

  // Decodes and verifies a CA-signed revocation list (EncodeRevocationList's bytes + signature).
  // kCorrupt when it does not decode or the CA did not sign it.
  Result<RevocationList> VerifyRevocationList(const Bytes& body, const Bytes& signature) const;
  // Adopts a verified list when its serial is higher than the one held; returns whether it did.
  bool Adopt(const RevocationList& list);
  bool IsRevoked(const std::string& robot_id) const;
  uint64_t revocation_serial() const;

 private:
  TeamTrust() = default;
  void* ca_ = nullptr;  // X509*
  mutable std::mutex mu_;
  RevocationList revocations_;
};

Bytes EncodeRevocationList(const RevocationList& list);
// The CA's signature over a list (`ca` loaded from the team CA's certificate and key).
Result<Bytes> SignRevocationList(const ModelSigner& ca, const RevocationList& list);

// The bytes an envelope signature covers: a domain tag, then owner, learner, kind, version, schema and
// checksum, each length-prefixed (the checksum covers meta and payload).
Bytes SignedEnvelopeBytes(const WireModel& wire);

}  // namespace rmx::core
