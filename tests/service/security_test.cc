// Security of the service: TLS and mutual TLS from certificate files (made with openssl at test
// time), bearer tokens for model management and for tracking, open health checks and reflection,
// the plaintext health port, the metrics endpoint's bind address, the data root's confinement, and
// headtrackd plus the CLI with the certificates deploy/gen-secrets.sh makes.
#include <grpcpp/grpcpp.h>
#include <signal.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>
#include <vector>

#include "absl/strings/match.h"
#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_split.h"
#include "absl/synchronization/mutex.h"
#include "client/client.h"
#include "core/dataset.h"
#include "core/file_util.h"
#include "grpc/health/v1/health.grpc.pb.h"
#include "grpc/reflection/v1alpha/reflection.grpc.pb.h"
#include "gtest/gtest.h"
#include "server/model_repository.h"
#include "tests/service/service_test_util.h"

namespace headtrack::testing {
namespace {

namespace fs = std::filesystem;
using grpc::health::v1::HealthCheckResponse;

constexpr auto kTimeout = std::chrono::seconds(60);
constexpr char kAdminToken[] = "admin-3f9c2b7e1d";
constexpr char kTrackToken[] = "track-8a41e06c5f";

// A CA with a server certificate (localhost, 127.0.0.1) and a client certificate, plus a second,
// unrelated CA with its own client certificate. Made once per test binary.
struct Pki {
  std::string dir;
  std::string ca, server_cert, server_key, client_cert, client_key;
  std::string other_ca, other_client_cert, other_client_key;
  std::string error;  // why it could not be made
};

absl::Status Openssl(const std::vector<std::string>& args) {
  std::vector<std::string> argv = {"openssl"};
  argv.insert(argv.end(), args.begin(), args.end());
  auto r = RunCommand(argv, "");
  if (!r.ok()) return r.status();
  if (r->exit_code != 0) {
    return absl::InternalError(absl::StrCat("openssl ", args[0], " failed: ", r->output));
  }
  return absl::OkStatus();
}

absl::Status MakeCa(const std::string& dir, const std::string& name, const std::string& cnf) {
  const std::string key = dir + "/" + name + ".key";
  if (auto s = Openssl({"genpkey", "-algorithm", "EC", "-pkeyopt", "ec_paramgen_curve:P-256", "-out", key}); !s.ok()) {
    return s;
  }
  return Openssl({"req", "-config", cnf, "-new", "-x509", "-key", key, "-subj", "/CN=" + name, "-extensions", "ca",
                  "-days", "2", "-out", dir + "/" + name + ".crt"});
}

// <dir>/<name>.crt and .key, signed by <dir>/<ca>.crt with the extensions section `ext`.
absl::Status MakeLeaf(const std::string& dir, const std::string& name, const std::string& ca, const std::string& ext,
                      const std::string& cnf) {
  const std::string key = dir + "/" + name + ".key", csr = dir + "/" + name + ".csr";
  if (auto s = Openssl({"genpkey", "-algorithm", "EC", "-pkeyopt", "ec_paramgen_curve:P-256", "-out", key}); !s.ok()) {
    return s;
  }
  if (auto s = Openssl({"req", "-config", cnf, "-new", "-key", key, "-subj", "/CN=" + name, "-out", csr}); !s.ok()) {
    return s;
  }
  return Openssl({"x509", "-req", "-in", csr, "-CA", dir + "/" + ca + ".crt", "-CAkey", dir + "/" + ca + ".key",
                  "-set_serial", std::to_string(name.size() * 7919 + ext.size()), "-extfile", cnf, "-extensions", ext,
                  "-days", "2", "-out", dir + "/" + name + ".crt"});
}

// The directory the certificates (private keys among them) are written to: made on first use,
// and removed by the environment below once every test of the binary has run.
ScratchDir*& CertificateDir() {
  static ScratchDir* dir = nullptr;
  return dir;
}

class CertificateCleanup : public ::testing::Environment {
 public:
  void TearDown() override {
    delete CertificateDir();
    CertificateDir() = nullptr;
  }
};
::testing::Environment* const kCertificateCleanup = ::testing::AddGlobalTestEnvironment(new CertificateCleanup);

const Pki& Certificates() {
  static const Pki* const kPki = [] {
    auto* p = new Pki();
    CertificateDir() = new ScratchDir();
    p->dir = CertificateDir()->path();
    if (!OnPath("openssl")) {
      p->error = "openssl is not installed; run scripts/install-deps.sh";
      return p;
    }
    const std::string cnf = p->dir + "/openssl.cnf";
    std::ofstream(cnf) << "[req]\ndistinguished_name = dn\nprompt = no\n[dn]\nCN = test\n"
                          "[ca]\nbasicConstraints = critical, CA:TRUE\nkeyUsage = critical, keyCertSign, cRLSign\n"
                          "[server]\nbasicConstraints = critical, CA:FALSE\nextendedKeyUsage = serverAuth\n"
                          "subjectAltName = DNS:localhost, IP:127.0.0.1\n"
                          "[client]\nbasicConstraints = critical, CA:FALSE\nextendedKeyUsage = clientAuth\n";
    for (const absl::Status& s : {MakeCa(p->dir, "ca", cnf), MakeLeaf(p->dir, "server", "ca", "server", cnf),
                                  MakeLeaf(p->dir, "client", "ca", "client", cnf), MakeCa(p->dir, "other-ca", cnf),
                                  MakeLeaf(p->dir, "other-client", "other-ca", "client", cnf)}) {
      if (!s.ok() && p->error.empty()) p->error = std::string(s.message());
    }
    p->ca = p->dir + "/ca.crt";
    p->server_cert = p->dir + "/server.crt";
    p->server_key = p->dir + "/server.key";
    p->client_cert = p->dir + "/client.crt";
    p->client_key = p->dir + "/client.key";
    p->other_ca = p->dir + "/other-ca.crt";
    p->other_client_cert = p->dir + "/other-client.crt";
    p->other_client_key = p->dir + "/other-client.key";
    return p;
  }();
  return *kPki;
}

#define REQUIRE_CERTIFICATES() \
  ASSERT_TRUE(Certificates().error.empty()) << "cannot make test certificates: " << Certificates().error

std::string WriteFile(const ScratchDir& dir, const std::string& name, const std::string& contents) {
  const std::string path = dir.Sub(name);
  std::ofstream(path) << contents;
  return path;
}

// A test server serving model "m", with TLS when `tls`, mTLS when `mtls`, and the tokens that are
// non-empty (written to files, with a trailing newline the server must trim).
struct SecureServer {
  ScratchDir dir;
  std::unique_ptr<server::HeadtrackServer> server;
};

absl::StatusOr<std::unique_ptr<SecureServer>> StartSecureServer(bool tls, bool mtls, const std::string& admin_token,
                                                                const std::string& track_token,
                                                                server::ServerOptions* options_out = nullptr) {
  auto s = std::make_unique<SecureServer>();
  server::ServerOptions options = TestServerOptions(s->dir.Sub("repo"));
  if (tls) {
    options.tls_cert_file = Certificates().server_cert;
    options.tls_key_file = Certificates().server_key;
  }
  if (mtls) options.tls_client_ca_file = Certificates().ca;
  if (!admin_token.empty()) options.admin_token_file = WriteFile(s->dir, "admin-token", admin_token + "\n");
  if (!track_token.empty()) options.track_token_file = WriteFile(s->dir, "track-token", "  " + track_token + "\n");
  auto started = StartTestServer(options);
  if (!started.ok()) return started.status();
  s->server = *std::move(started);
  if (auto p = s->server->repository().Publish("m", QuickModel()); !p.ok()) return p.status();
  if (options_out != nullptr) *options_out = options;
  return s;
}

struct ClientSetup {
  bool tls = false;
  std::string ca, cert, key, server_name;
  std::string token;
};

absl::StatusOr<std::unique_ptr<client::Client>> Connect(const std::string& address, const ClientSetup& setup) {
  client::ClientOptions options;
  options.rpc_timeout = absl::Seconds(10);
  options.connect_timeout = absl::Seconds(10);
  options.tls.enabled = setup.tls;
  options.tls.root_ca_file = setup.ca;
  options.tls.cert_file = setup.cert;
  options.tls.key_file = setup.key;
  options.tls.server_name_override = setup.server_name;
  options.bearer_token = setup.token;
  return client::Client::Create(address, options);
}

ClientSetup TrustingClient() {
  ClientSetup c;
  c.tls = true;
  c.ca = Certificates().ca;
  return c;
}

ClientSetup WithToken(ClientSetup c, const std::string& token) {
  c.token = token;
  return c;
}

v1::TrackFrameRequest OneFrame() {
  const LabelledSequence& seq = QuickSequences()[0];
  v1::TrackFrameRequest request;
  *request.mutable_config() = ConfigFor(seq, "m");
  *request.mutable_frame() = FrameOf(seq, 10);
  return request;
}

absl::StatusCode TrackFrameCode(client::Client& c) { return c.TrackFrame(OneFrame()).status().code(); }

// Sends `frames` frames over a Track stream; the stream's final status (with every response
// checked for in-band errors, and their number checked, when it is OK).
absl::Status TrackStreamStatus(client::Client& c, int frames) {
  const LabelledSequence& seq = QuickSequences()[0];
  auto stream = c.OpenTrackStream(ConfigFor(seq, "m"));
  if (!stream.ok()) return stream.status();
  for (int i = 0; i < frames; ++i) {
    if (absl::Status s = (*stream)->Send(FrameOf(seq, i)); !s.ok()) return s;
  }
  const absl::Status closed = (*stream)->Close();
  if (!closed.ok()) return closed;
  int answered = 0;
  for (;;) {
    auto r = (*stream)->Receive();
    if (!r.ok()) break;
    if (r->has_error()) return absl::Status(static_cast<absl::StatusCode>(r->error().code()), r->error().message());
    ++answered;
  }
  if (answered != frames) return absl::InternalError(absl::StrCat(answered, " of ", frames, " frames answered"));
  return absl::OkStatus();
}

// Train (streamed upload of one sequence), LoadModel and UnloadModel: their status codes.
struct AdminCodes {
  absl::StatusCode train, load, unload;
};

AdminCodes AdminCallCodes(client::Client& c, const ScratchDir& dir) {
  const std::string seq_dir = dir.Sub("upload");
  if (!fs::exists(seq_dir)) SaveSequence(QuickSequences()[0], seq_dir).IgnoreError();
  v1::TrainConfig config;
  config.set_model_name("trained");
  config.set_threads(2);
  AdminCodes codes;
  codes.train = c.Train(config, {seq_dir}).status().code();
  codes.load = c.LoadModel("m").status().code();
  codes.unload = c.UnloadModel("m").status().code();
  return codes;
}

HealthCheckResponse::ServingStatus Health(const std::string& address,
                                          const std::shared_ptr<grpc::ChannelCredentials>& credentials) {
  auto stub = grpc::health::v1::Health::NewStub(grpc::CreateChannel(address, credentials));
  grpc::ClientContext context;
  context.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(10));
  grpc::health::v1::HealthCheckRequest request;
  HealthCheckResponse response;
  const grpc::Status status = stub->Check(&context, request, &response);
  return status.ok() ? response.status() : HealthCheckResponse::UNKNOWN;
}

std::shared_ptr<grpc::ChannelCredentials> TrustingCredentials() {
  grpc::SslCredentialsOptions ssl;
  ssl.pem_root_certs = *ReadFileToString(Certificates().ca);
  return grpc::SslCredentials(ssl);
}

// ---------------------------------------------------------------------------------------------
// TLS and mutual TLS

TEST(Security, TrackingWorksOverTls) {
  REQUIRE_CERTIFICATES();
  auto s = StartSecureServer(/*tls=*/true, /*mtls=*/false, "", "");
  ASSERT_TRUE(s.ok()) << s.status();
  auto c = Connect((*s)->server->grpc_address(), TrustingClient());
  ASSERT_TRUE(c.ok()) << c.status();
  auto r = (*c)->TrackFrame(OneFrame());
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_FALSE(r->has_error()) << r->error().message();
  EXPECT_EQ(r->model_name(), "m");
  EXPECT_TRUE(TrackStreamStatus(**c, 30).ok());
}

TEST(Security, APlaintextClientCannotTalkToATlsServer) {
  REQUIRE_CERTIFICATES();
  auto s = StartSecureServer(true, false, "", "");
  ASSERT_TRUE(s.ok()) << s.status();
  auto c = Connect((*s)->server->grpc_address(), ClientSetup{});
  ASSERT_TRUE(c.ok());
  EXPECT_EQ(TrackFrameCode(**c), absl::StatusCode::kUnavailable);
}

TEST(Security, AClientThatDoesNotTrustTheServersCaIsRefused) {
  REQUIRE_CERTIFICATES();
  auto s = StartSecureServer(true, false, "", "");
  ASSERT_TRUE(s.ok()) << s.status();
  ClientSetup wrong_ca = TrustingClient();
  wrong_ca.ca = Certificates().other_ca;
  auto c = Connect((*s)->server->grpc_address(), wrong_ca);
  ASSERT_TRUE(c.ok());
  EXPECT_EQ(TrackFrameCode(**c), absl::StatusCode::kUnavailable);
}

TEST(Security, TheServerNameOverrideIsWhatTheCertificateIsCheckedAgainst) {
  REQUIRE_CERTIFICATES();
  auto s = StartSecureServer(true, false, "", "");
  ASSERT_TRUE(s.ok()) << s.status();
  ClientSetup right = TrustingClient();
  right.server_name = "localhost";
  ClientSetup wrong = TrustingClient();
  wrong.server_name = "not-in-the-certificate.example";
  auto good = Connect((*s)->server->grpc_address(), right);
  auto bad = Connect((*s)->server->grpc_address(), wrong);
  ASSERT_TRUE(good.ok() && bad.ok());
  EXPECT_EQ(TrackFrameCode(**good), absl::StatusCode::kOk);
  EXPECT_EQ(TrackFrameCode(**bad), absl::StatusCode::kUnavailable);
}

TEST(Security, MutualTlsRefusesAClientWithoutACertificate) {
  REQUIRE_CERTIFICATES();
  auto s = StartSecureServer(true, /*mtls=*/true, "", "");
  ASSERT_TRUE(s.ok()) << s.status();
  auto c = Connect((*s)->server->grpc_address(), TrustingClient());
  ASSERT_TRUE(c.ok());
  EXPECT_EQ(TrackFrameCode(**c), absl::StatusCode::kUnavailable);
  EXPECT_FALSE((*c)->ListModels().ok());
}

TEST(Security, MutualTlsAcceptsAClientCertificateSignedByTheCa) {
  REQUIRE_CERTIFICATES();
  auto s = StartSecureServer(true, true, "", "");
  ASSERT_TRUE(s.ok()) << s.status();
  ClientSetup setup = TrustingClient();
  setup.cert = Certificates().client_cert;
  setup.key = Certificates().client_key;
  auto c = Connect((*s)->server->grpc_address(), setup);
  ASSERT_TRUE(c.ok()) << c.status();
  EXPECT_EQ(TrackFrameCode(**c), absl::StatusCode::kOk);
  EXPECT_TRUE(TrackStreamStatus(**c, 30).ok());
}

TEST(Security, MutualTlsRefusesAClientCertificateFromAnotherCa) {
  REQUIRE_CERTIFICATES();
  auto s = StartSecureServer(true, true, "", "");
  ASSERT_TRUE(s.ok()) << s.status();
  ClientSetup setup = TrustingClient();
  setup.cert = Certificates().other_client_cert;
  setup.key = Certificates().other_client_key;
  auto c = Connect((*s)->server->grpc_address(), setup);
  ASSERT_TRUE(c.ok()) << c.status();
  EXPECT_EQ(TrackFrameCode(**c), absl::StatusCode::kUnavailable);
}

TEST(Security, BadCertificateKeyOrTokenFilesStopTheStartWithAnErrorNamingTheFile) {
  REQUIRE_CERTIFICATES();
  ScratchDir dir;
  const std::string garbage = WriteFile(dir, "garbage.pem", "this is not PEM\n");
  const std::string empty_token = WriteFile(dir, "empty-token", " \n\t\n");
  const std::string missing = dir.Sub("missing.pem");
  struct Case {
    std::string what, cert, key, client_ca, admin_token, track_token, expect_in_message;
  };
  const Pki& p = Certificates();
  const std::vector<Case> cases = {
      {"missing certificate", missing, p.server_key, "", "", "", missing},
      {"garbage certificate", garbage, p.server_key, "", "", "", garbage},
      {"missing key", p.server_cert, missing, "", "", "", missing},
      {"garbage key", p.server_cert, garbage, "", "", "", garbage},
      {"key of another certificate", p.server_cert, p.client_key, "", "", "", p.client_key},
      {"certificate without key", p.server_cert, "", "", "", "", "--tls-key"},
      {"client CA without certificate", "", "", p.ca, "", "", "--tls-client-ca"},
      {"garbage client CA", p.server_cert, p.server_key, garbage, "", "", garbage},
      {"missing admin token", "", "", "", missing, "", missing},
      {"empty track token", "", "", "", "", empty_token, empty_token},
  };
  for (const Case& c : cases) {
    server::ServerOptions options = TestServerOptions(dir.Sub("repo"));
    options.tls_cert_file = c.cert;
    options.tls_key_file = c.key;
    options.tls_client_ca_file = c.client_ca;
    options.admin_token_file = c.admin_token;
    options.track_token_file = c.track_token;
    auto server = server::HeadtrackServer::Start(options);
    ASSERT_FALSE(server.ok()) << c.what;
    EXPECT_EQ(server.status().code(), absl::StatusCode::kInvalidArgument) << c.what << ": " << server.status();
    EXPECT_TRUE(absl::StrContains(server.status().message(), c.expect_in_message)) << c.what << ": " << server.status();
  }
}

// ---------------------------------------------------------------------------------------------
// Bearer tokens

TEST(Security, TrainLoadAndUnloadWithoutATokenAreUnauthenticated) {
  REQUIRE_CERTIFICATES();
  auto s = StartSecureServer(true, false, kAdminToken, kTrackToken);
  ASSERT_TRUE(s.ok()) << s.status();
  auto c = Connect((*s)->server->grpc_address(), TrustingClient());
  ASSERT_TRUE(c.ok());
  const AdminCodes codes = AdminCallCodes(**c, (*s)->dir);
  EXPECT_EQ(codes.train, absl::StatusCode::kUnauthenticated);
  EXPECT_EQ(codes.load, absl::StatusCode::kUnauthenticated);
  EXPECT_EQ(codes.unload, absl::StatusCode::kUnauthenticated);
  EXPECT_TRUE((*s)->server->repository().Resolve("m").ok()) << "the refused unload must not have happened";
  EXPECT_FALSE((*s)->server->repository().Resolve("trained").ok()) << "the refused training must not publish";
  auto status = (*c)->LoadModel("m").status();
  EXPECT_TRUE(absl::StrContains(status.message(), "admin token")) << status;
}

TEST(Security, TrainLoadAndUnloadWithAWrongTokenAreUnauthenticated) {
  REQUIRE_CERTIFICATES();
  auto s = StartSecureServer(true, false, kAdminToken, kTrackToken);
  ASSERT_TRUE(s.ok()) << s.status();
  // A prefix of the right token, the right token with a suffix, and the track token.
  for (const std::string& wrong :
       {std::string(kAdminToken).substr(0, 8), std::string(kAdminToken) + "x", std::string(kTrackToken)}) {
    auto c = Connect((*s)->server->grpc_address(), WithToken(TrustingClient(), wrong));
    ASSERT_TRUE(c.ok());
    const AdminCodes codes = AdminCallCodes(**c, (*s)->dir);
    EXPECT_EQ(codes.train, absl::StatusCode::kUnauthenticated) << wrong;
    EXPECT_EQ(codes.load, absl::StatusCode::kUnauthenticated) << wrong;
    EXPECT_EQ(codes.unload, absl::StatusCode::kUnauthenticated) << wrong;
  }
  EXPECT_FALSE((*s)->server->repository().Resolve("trained").ok());
}

TEST(Security, TrainLoadAndUnloadWithTheAdminTokenWork) {
  REQUIRE_CERTIFICATES();
  auto s = StartSecureServer(true, false, kAdminToken, kTrackToken);
  ASSERT_TRUE(s.ok()) << s.status();
  auto c = Connect((*s)->server->grpc_address(), WithToken(TrustingClient(), kAdminToken));
  ASSERT_TRUE(c.ok());
  const AdminCodes codes = AdminCallCodes(**c, (*s)->dir);
  EXPECT_EQ(codes.train, absl::StatusCode::kOk);
  EXPECT_EQ(codes.load, absl::StatusCode::kOk);
  EXPECT_EQ(codes.unload, absl::StatusCode::kOk);
  EXPECT_TRUE((*s)->server->repository().Resolve("trained").ok());
}

TEST(Security, ListModelsAndGetModelTakeEitherTokenButNotNone) {
  REQUIRE_CERTIFICATES();
  auto s = StartSecureServer(true, false, kAdminToken, kTrackToken);
  ASSERT_TRUE(s.ok()) << s.status();
  const std::string address = (*s)->server->grpc_address();
  auto none = Connect(address, TrustingClient());
  auto wrong = Connect(address, WithToken(TrustingClient(), "nope"));
  ASSERT_TRUE(none.ok() && wrong.ok());
  EXPECT_EQ((*none)->ListModels().status().code(), absl::StatusCode::kUnauthenticated);
  EXPECT_EQ((*none)->GetModel("m").status().code(), absl::StatusCode::kUnauthenticated);
  EXPECT_EQ((*wrong)->ListModels().status().code(), absl::StatusCode::kUnauthenticated);
  for (const char* token : {kAdminToken, kTrackToken}) {
    auto c = Connect(address, WithToken(TrustingClient(), token));
    ASSERT_TRUE(c.ok());
    auto list = (*c)->ListModels();
    ASSERT_TRUE(list.ok()) << list.status();
    EXPECT_EQ(list->models_size(), 1);
    EXPECT_TRUE((*c)->GetModel("m").ok());
  }
}

TEST(Security, TrackingNeedsTheTrackToken) {
  REQUIRE_CERTIFICATES();
  auto s = StartSecureServer(true, false, kAdminToken, kTrackToken);
  ASSERT_TRUE(s.ok()) << s.status();
  const std::string address = (*s)->server->grpc_address();
  auto none = Connect(address, TrustingClient());
  auto wrong = Connect(address, WithToken(TrustingClient(), std::string(kTrackToken) + "0"));
  auto right = Connect(address, WithToken(TrustingClient(), kTrackToken));
  ASSERT_TRUE(none.ok() && wrong.ok() && right.ok());
  EXPECT_EQ(TrackFrameCode(**none), absl::StatusCode::kUnauthenticated);
  EXPECT_EQ(TrackStreamStatus(**none, 5).code(), absl::StatusCode::kUnauthenticated);
  EXPECT_EQ(TrackFrameCode(**wrong), absl::StatusCode::kUnauthenticated);
  EXPECT_EQ(TrackStreamStatus(**wrong, 5).code(), absl::StatusCode::kUnauthenticated);
  EXPECT_EQ(TrackFrameCode(**right), absl::StatusCode::kOk);
  EXPECT_TRUE(TrackStreamStatus(**right, 30).ok());
}

TEST(Security, TheAdminTokenDoesNotOpenTrackingNorTheTrackTokenModelManagement) {
  REQUIRE_CERTIFICATES();
  auto s = StartSecureServer(true, false, kAdminToken, kTrackToken);
  ASSERT_TRUE(s.ok()) << s.status();
  auto admin = Connect((*s)->server->grpc_address(), WithToken(TrustingClient(), kAdminToken));
  auto track = Connect((*s)->server->grpc_address(), WithToken(TrustingClient(), kTrackToken));
  ASSERT_TRUE(admin.ok() && track.ok());
  EXPECT_EQ(TrackFrameCode(**admin), absl::StatusCode::kUnauthenticated);
  EXPECT_EQ(TrackStreamStatus(**admin, 5).code(), absl::StatusCode::kUnauthenticated);
  EXPECT_EQ((*track)->LoadModel("m").status().code(), absl::StatusCode::kUnauthenticated);
  EXPECT_EQ((*track)->UnloadModel("m").status().code(), absl::StatusCode::kUnauthenticated);
}

TEST(Security, WithOnlyAnAdminTokenTrackingIsOpenAndModelCallsAreNot) {
  auto s = StartSecureServer(/*tls=*/false, false, kAdminToken, "");
  ASSERT_TRUE(s.ok()) << s.status();
  auto c = Connect((*s)->server->grpc_address(), ClientSetup{});
  ASSERT_TRUE(c.ok());
  EXPECT_EQ(TrackFrameCode(**c), absl::StatusCode::kOk);
  EXPECT_EQ((*c)->ListModels().status().code(), absl::StatusCode::kUnauthenticated);
  EXPECT_EQ((*c)->UnloadModel("m").status().code(), absl::StatusCode::kUnauthenticated);
}

TEST(Security, TheBenchEchoNeedsTheTrackTokenLikeTracking) {
  auto s = StartSecureServer(false, false, kAdminToken, kTrackToken);
  ASSERT_TRUE(s.ok()) << s.status();
  auto echo = [&](const std::string& token) {
    auto c = Connect((*s)->server->grpc_address(), WithToken(ClientSetup{}, token));
    if (!c.ok()) return grpc::StatusCode::INTERNAL;
    auto stub = v1::Bench::NewStub((*c)->NextChannel());
    grpc::ClientContext context;
    context.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(10));
    auto stream = stub->Echo(&context);
    v1::EchoMessage m;
    m.set_payload("ping");
    stream->Write(m);
    stream->WritesDone();
    v1::EchoMessage back;
    while (stream->Read(&back)) {
    }
    return stream->Finish().error_code();
  };
  EXPECT_EQ(echo(""), grpc::StatusCode::UNAUTHENTICATED);
  EXPECT_EQ(echo(kAdminToken), grpc::StatusCode::UNAUTHENTICATED);
  EXPECT_EQ(echo(kTrackToken), grpc::StatusCode::OK);
}

TEST(Security, AReconnectedTrackStreamSendsTheTokenAgain) {
  REQUIRE_CERTIFICATES();
  server::ServerOptions options;
  auto first = StartSecureServer(true, false, kAdminToken, kTrackToken, &options);
  ASSERT_TRUE(first.ok()) << first.status();
  // The restart serves the same repository, certificate and tokens on the same port.
  options.grpc_address = (*first)->server->grpc_address();
  ClientSetup setup = WithToken(TrustingClient(), kTrackToken);
  client::ClientOptions client_options;
  client_options.tls.root_ca_file = setup.ca;
  client_options.bearer_token = setup.token;
  client_options.reconnect.initial_backoff = absl::Milliseconds(20);
  client_options.reconnect.max_backoff = absl::Milliseconds(200);
  auto c = client::Client::Create(options.grpc_address, client_options);
  ASSERT_TRUE(c.ok());
  const LabelledSequence& seq = QuickSequences()[0];
  constexpr int kFrames = 200;
  absl::Mutex mu;
  std::vector<v1::TrackResponse> got;
  auto stream = (*c)->OpenTrackStream(ConfigFor(seq, "m"), [&](const v1::TrackResponse& r) {
    absl::MutexLock lock(&mu);
    got.push_back(r);
  });
  ASSERT_TRUE(stream.ok());
  std::thread sender([&] {
    for (int i = 0; i < kFrames; ++i) {
      v1::Frame f = FrameOf(seq, i % static_cast<int>(seq.frames.size()));
      f.set_frame_id(i);
      if (!(*stream)->Send(std::move(f)).ok()) return;
    }
  });
  auto answered = [&] {
    absl::MutexLock lock(&mu);
    return got.size();
  };
  ASSERT_TRUE(WaitFor([&] { return answered() >= 30; }, kTimeout));
  (*first)->server->Shutdown();
  (*first)->server.reset();
  auto second = StartTestServer(options);
  ASSERT_TRUE(second.ok()) << second.status();
  sender.join();
  const absl::Status closed = (*stream)->Close();
  ASSERT_TRUE(closed.ok()) << closed;
  EXPECT_GE((*stream)->reconnects(), 1);
  absl::MutexLock lock(&mu);
  ASSERT_EQ(got.size(), static_cast<size_t>(kFrames));
  for (int i = 0; i < kFrames; ++i) {
    EXPECT_FALSE(got[i].has_error()) << i << ": " << got[i].error().message();
  }
}

// ---------------------------------------------------------------------------------------------
// Health, metrics

TEST(Security, HealthChecksNeedNoToken) {
  REQUIRE_CERTIFICATES();
  auto s = StartSecureServer(true, false, kAdminToken, kTrackToken);
  ASSERT_TRUE(s.ok()) << s.status();
  EXPECT_EQ(Health((*s)->server->grpc_address(), TrustingCredentials()), HealthCheckResponse::SERVING);
}

TEST(Security, TheHealthPortAnswersHealthInPlaintextAndNothingElse) {
  REQUIRE_CERTIFICATES();
  ScratchDir dir;
  server::ServerOptions options = TestServerOptions(dir.Sub("repo"));
  options.tls_cert_file = Certificates().server_cert;
  options.tls_key_file = Certificates().server_key;
  options.tls_client_ca_file = Certificates().ca;
  options.health_address = "127.0.0.1:0";
  auto server = StartTestServer(options);
  ASSERT_TRUE(server.ok()) << server.status();
  const std::string health = (*server)->health_address();
  ASSERT_TRUE(absl::StartsWith(health, "127.0.0.1:")) << health;
  EXPECT_NE(health, (*server)->grpc_address());
  EXPECT_TRUE(absl::StrContains((*server)->ReadyLine(), " health=" + health + " ")) << (*server)->ReadyLine();
  const auto plaintext = grpc::InsecureChannelCredentials();
  // It follows the main port: NOT_SERVING with no model, SERVING once one is published.
  EXPECT_EQ(Health(health, plaintext), HealthCheckResponse::NOT_SERVING);
  ASSERT_TRUE((*server)->repository().Publish("m", QuickModel()).ok());
  EXPECT_TRUE(WaitFor([&] { return Health(health, plaintext) == HealthCheckResponse::SERVING; }, kTimeout));
  // The tracking service is not there.
  auto c = Connect(health, ClientSetup{});
  ASSERT_TRUE(c.ok());
  EXPECT_EQ(TrackFrameCode(**c), absl::StatusCode::kUnimplemented);
  EXPECT_EQ((*c)->ListModels().status().code(), absl::StatusCode::kUnimplemented);
  (*server)->Shutdown();
  EXPECT_NE(Health(health, plaintext), HealthCheckResponse::SERVING);
}

// Local IPv4 addresses (hex as in /proc/net/tcp) of listening sockets on `port`, and whether
// any IPv6 socket listens on it.
std::vector<std::string> ListeningAddresses(int port, bool* ipv6) {
  std::vector<std::string> out;
  *ipv6 = false;
  for (const char* table : {"/proc/net/tcp", "/proc/net/tcp6"}) {
    std::ifstream in(table);
    std::string line;
    std::getline(in, line);  // header
    while (std::getline(in, line)) {
      const std::vector<std::string> f = absl::StrSplit(line, ' ', absl::SkipEmpty());
      if (f.size() < 4 || f[3] != "0A") continue;  // TCP_LISTEN
      const size_t colon = f[1].rfind(':');
      int p = 0;
      if (colon == std::string::npos || !absl::SimpleHexAtoi(f[1].substr(colon + 1), &p) || p != port) continue;
      if (absl::EndsWith(table, "6")) {
        *ipv6 = true;
      } else {
        out.push_back(f[1].substr(0, colon));
      }
    }
  }
  return out;
}

TEST(Security, TheMetricsEndpointListensOnlyOnItsConfiguredAddress) {
  ScratchDir dir;
  server::ServerOptions options = TestServerOptions(dir.Sub("repo"));
  options.metrics_address = "127.0.0.1:0";
  auto server = StartTestServer(options);
  ASSERT_TRUE(server.ok()) << server.status();
  const std::string metrics = (*server)->metrics_address();
  ASSERT_TRUE(absl::StartsWith(metrics, "127.0.0.1:")) << metrics;
  int port = 0;
  ASSERT_TRUE(absl::SimpleAtoi(metrics.substr(metrics.rfind(':') + 1), &port));
  bool ipv6 = false;
  const std::vector<std::string> addresses = ListeningAddresses(port, &ipv6);
  ASSERT_EQ(addresses.size(), 1u) << "listening sockets on port " << port;
  EXPECT_EQ(addresses[0], "0100007F") << "127.0.0.1 is 0100007F; 00000000 would be every interface";
  EXPECT_FALSE(ipv6);
  auto text = HttpGet(metrics, "/metrics");
  ASSERT_TRUE(text.ok()) << text.status();
  EXPECT_TRUE(absl::StrContains(*text, "headtrack_active_streams"));
}

// ---------------------------------------------------------------------------------------------
// The data root

struct DataRootServer {
  ScratchDir dir;
  std::string root, outside;
  std::unique_ptr<server::HeadtrackServer> server;
  std::unique_ptr<client::Client> client;

  absl::Status Train(const std::string& sequence) {
    v1::TrainConfig config;
    config.set_model_name("fromroot");
    config.set_threads(2);
    config.add_data_root_sequences(sequence);
    return client->Train(config, {}).status();
  }
};

// A data root holding sequence "inside", and a valid sequence "outside/seq" next to the root.
std::unique_ptr<DataRootServer> StartDataRootServer() {
  auto d = std::make_unique<DataRootServer>();
  d->root = d->dir.Sub("root");
  d->outside = d->dir.Sub("outside");
  if (!SaveSequence(QuickSequences()[0], d->root + "/inside").ok()) return nullptr;
  if (!SaveSequence(QuickSequences()[1], d->outside + "/seq").ok()) return nullptr;
  server::ServerOptions options = TestServerOptions(d->dir.Sub("repo"));
  options.data_root = d->root;
  auto server = StartTestServer(options);
  if (!server.ok()) return nullptr;
  d->server = *std::move(server);
  auto c = client::Client::Create(d->server->grpc_address());
  if (!c.ok()) return nullptr;
  d->client = *std::move(c);
  return d;
}

TEST(Security, TrainingFromAPathThatLeavesTheDataRootIsRefused) {
  auto d = StartDataRootServer();
  ASSERT_NE(d, nullptr);
  for (const std::string& escape :
       {std::string("../outside/seq"), std::string("inside/../../outside/seq"), d->outside + "/seq"}) {
    const absl::Status s = d->Train(escape);
    EXPECT_EQ(s.code(), absl::StatusCode::kInvalidArgument) << escape << ": " << s;
  }
  EXPECT_FALSE(d->server->repository().Resolve("fromroot").ok());
  // The same server trains from inside the root.
  EXPECT_TRUE(d->Train("inside").ok());
}

TEST(Security, TrainingThroughASymlinkThatLeavesTheDataRootIsRefused) {
  auto d = StartDataRootServer();
  ASSERT_NE(d, nullptr);
  fs::create_directory_symlink(d->outside + "/seq", d->root + "/escape");
  const absl::Status s = d->Train("escape");
  EXPECT_EQ(s.code(), absl::StatusCode::kPermissionDenied) << s;
  EXPECT_TRUE(absl::StrContains(s.message(), "outside the data root")) << s;
  EXPECT_FALSE(absl::StrContains(s.message(), d->outside)) << "the error must not reveal server paths: " << s;
  EXPECT_FALSE(d->server->repository().Resolve("fromroot").ok());
}

TEST(Security, TrainingFromASequenceWithASymlinkedFileOutsideTheDataRootIsRefused) {
  auto d = StartDataRootServer();
  ASSERT_NE(d, nullptr);
  ASSERT_TRUE(SaveSequence(QuickSequences()[1], d->root + "/linked").ok());
  fs::remove(d->root + "/linked/labels.csv");
  fs::create_symlink(d->outside + "/seq/labels.csv", d->root + "/linked/labels.csv");
  EXPECT_EQ(d->Train("linked").code(), absl::StatusCode::kPermissionDenied);
  // A symlinked depth directory too.
  ASSERT_TRUE(SaveSequence(QuickSequences()[1], d->root + "/linked-depth").ok());
  fs::remove_all(d->root + "/linked-depth/depth");
  fs::create_directory_symlink(d->outside + "/seq/depth", d->root + "/linked-depth/depth");
  EXPECT_EQ(d->Train("linked-depth").code(), absl::StatusCode::kPermissionDenied);
  EXPECT_FALSE(d->server->repository().Resolve("fromroot").ok());
}

TEST(Security, ASymlinkThatStaysInsideTheDataRootStillTrains) {
  auto d = StartDataRootServer();
  ASSERT_NE(d, nullptr);
  fs::create_directory_symlink(d->root + "/inside", d->root + "/alias");
  const absl::Status s = d->Train("alias");
  EXPECT_TRUE(s.ok()) << s;
}

// ---------------------------------------------------------------------------------------------
// headtrackd and the CLI with deploy/gen-secrets.sh's files

TEST(Security, HeadtrackdAndTheCliWorkWithTheCertificatesAndTokensOfGenSecrets) {
  ASSERT_TRUE(OnPath("openssl")) << "openssl is not installed; run scripts/install-deps.sh";
  ScratchDir dir;
  const std::string src = HEADTRACK_SOURCE_DIR, bin = HEADTRACK_BIN_DIR;
  const std::string secrets = dir.Sub("secrets");
  auto gen = RunCommand({"bash", src + "/deploy/gen-secrets.sh", secrets}, "");
  ASSERT_TRUE(gen.ok());
  ASSERT_EQ(gen->exit_code, 0) << gen->output;
  EXPECT_TRUE(absl::StrContains(gen->output, "kubectl -n default create secret generic headtrackd-tls")) << gen->output;
  const std::string s = secrets + "/";
  auto proc = Subprocess::Start({bin + "/headtrackd",
                                 "--grpc-address",
                                 "127.0.0.1:0",
                                 "--metrics-address",
                                 "off",
                                 "--health-address",
                                 "127.0.0.1:0",
                                 "--embedded-preset",
                                 "quick",
                                 "--tls-cert",
                                 s + "tls.crt",
                                 "--tls-key",
                                 s + "tls.key",
                                 "--tls-client-ca",
                                 s + "ca.crt",
                                 "--admin-token-file",
                                 s + "admin-token",
                                 "--track-token-file",
                                 s + "track-token",
                                 "--drain-timeout-s",
                                 "5"});
  ASSERT_TRUE(proc.ok());
  auto line = (*proc)->ReadLine(std::chrono::seconds(180));
  ASSERT_TRUE(line.ok()) << line.status();
  // headtrackd ready grpc=127.0.0.1:P metrics=off health=127.0.0.1:Q models=default:1
  const std::vector<std::string> parts = absl::StrSplit(*line, ' ');
  ASSERT_EQ(parts.size(), 6u) << *line;
  ASSERT_TRUE(absl::StartsWith(parts[2], "grpc=") && absl::StartsWith(parts[4], "health=")) << *line;
  const std::string grpc = parts[2].substr(5), health = parts[4].substr(7);
  EXPECT_EQ(Health(health, grpc::InsecureChannelCredentials()), HealthCheckResponse::SERVING);

  const std::vector<std::string> mtls = {"--tls-ca",       s + "ca.crt", "--tls-cert",
                                         s + "client.crt", "--tls-key",  s + "client.key"};
  auto models = [&](const std::vector<std::string>& extra) {
    std::vector<std::string> argv = {bin + "/headtrack", "models", "--server", grpc};
    argv.insert(argv.end(), extra.begin(), extra.end());
    return RunCommand(argv, "");
  };
  std::vector<std::string> with_admin = mtls;
  with_admin.insert(with_admin.end(), {"--token-file", s + "admin-token"});
  auto ok = models(with_admin);
  ASSERT_TRUE(ok.ok());
  EXPECT_EQ(ok->exit_code, 0) << ok->output;
  EXPECT_TRUE(absl::StrContains(ok->output, "default (latest available: 1)")) << ok->output;

  auto no_token = models(mtls);
  ASSERT_TRUE(no_token.ok());
  EXPECT_EQ(no_token->exit_code, 1) << no_token->output;
  EXPECT_TRUE(absl::StrContains(no_token->output, "needs the track or the admin token")) << no_token->output;

  auto no_client_cert = models({"--tls-ca", s + "ca.crt", "--token-file", s + "admin-token"});
  ASSERT_TRUE(no_client_cert.ok());
  EXPECT_EQ(no_client_cert->exit_code, 1) << no_client_cert->output;

  // Reflection needs no token (a client certificate, as every call under mTLS).
  {
    grpc::SslCredentialsOptions ssl;
    ssl.pem_root_certs = *ReadFileToString(s + "ca.crt");
    ssl.pem_cert_chain = *ReadFileToString(s + "client.crt");
    ssl.pem_private_key = *ReadFileToString(s + "client.key");
    auto reflection =
        grpc::reflection::v1alpha::ServerReflection::NewStub(grpc::CreateChannel(grpc, grpc::SslCredentials(ssl)));
    grpc::ClientContext context;
    context.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(10));
    auto rw = reflection->ServerReflectionInfo(&context);
    grpc::reflection::v1alpha::ServerReflectionRequest request;
    request.set_list_services("");
    EXPECT_TRUE(rw->Write(request));
    rw->WritesDone();
    grpc::reflection::v1alpha::ServerReflectionResponse response;
    bool listed = false;
    while (rw->Read(&response)) {
      for (const auto& service : response.list_services_response().service()) {
        listed = listed || service.name() == "headtrack.v1.HeadTracker";
      }
    }
    const grpc::Status status = rw->Finish();
    EXPECT_TRUE(status.ok()) << status.error_message();
    EXPECT_TRUE(listed);
  }

  // Tracking a sequence with the track token, through `headtrack track --server`.
  const std::string seq_dir = dir.Sub("seq");
  ASSERT_TRUE(SaveSequence(QuickSequences()[0], seq_dir).ok());
  std::vector<std::string> track = {bin + "/headtrack", "track", "--server", grpc, "--out", dir.Sub("out.csv")};
  track.insert(track.end(), mtls.begin(), mtls.end());
  track.insert(track.end(), {"--token-file", s + "track-token", seq_dir});
  auto tracked = RunCommand(track, "");
  ASSERT_TRUE(tracked.ok());
  EXPECT_EQ(tracked->exit_code, 0) << tracked->output;

  (*proc)->Signal(SIGTERM);
  auto code = (*proc)->Wait(std::chrono::seconds(30));
  ASSERT_TRUE(code.ok()) << code.status();
  EXPECT_EQ(*code, 0);
}

}  // namespace
}  // namespace headtrack::testing
