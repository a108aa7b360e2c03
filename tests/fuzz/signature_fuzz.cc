// Fuzz target: what a peer controls in a signed envelope and a revocation list, before anything is
// trusted: the signature field (CBOR {cert: DER, sig}) parsed and checked against the team CA
// (core::TeamTrust::VerifyModel), and a revocation list's body and signature
// (VerifyRevocationList, then Adopt). The CA is tests/fuzz/signature_ca.pem, whose key signed the
// corpus's valid seeds (made with make-team.sh and openssl dgst). Input: owner, learner, kind
// (strings), version u64, schema u32, checksum (string), signature, list body, list signature (bytes).
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>

#include "core/signature.h"
#include "fuzz/fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static rmx::core::TeamTrust* trust = [] {
    auto t = rmx::core::TeamTrust::Load(RMX_FUZZ_CA);
    if (!t.ok()) {
      std::fprintf(stderr, "signature fuzz: %s\n", t.status().ToString().c_str());
      std::abort();
    }
    return std::move(t).value().release();
  }();
  rmx::fuzz::Reader in(data, size);
  rmx::core::WireModel w;
  w.owner = in.String();
  w.learner = in.String();
  w.kind = in.String();
  w.version = in.U64();
  w.schema = in.U32();
  w.checksum = in.String();
  w.signature = in.Bytes();
  const std::vector<uint8_t> body = in.Bytes(), sig = in.Bytes();
  std::string detail;
  (void)trust->VerifyModel(w, &detail);
  auto list = trust->VerifyRevocationList(body, sig);
  if (list.ok()) (void)trust->Adopt(*list);
  return 0;
}
