/* doblab_outsider: an outside client of another DDS vendor (Eclipse Cyclone DDS 0.10, C, types
 * generated from idl/doblab.idl by idlc at build time) against a doblab run (docs/topics.md).
 * It uses only what docs/topics.md documents: topic names, type names, partitions,
 * QoS, XCDR1. Modes:
 *
 *   listen  subscribe late (after the plant's progress on doblab/progress, in the run's
 *           partition, reaches --after-k) to the session and to every topic of the run's
 *           partition; print what arrived as JSON lines (counts, first/last k, the session's run
 *           id, mode, digest check) when the run has finished.
 *   idle    join the domain and do nothing, for --seconds (or until SIGTERM).
 *   forge   learn the run id from doblab/session, join partition doblab.<run id>, and write
 *           forged states (k = -1, INT64_MIN, 10^12, NaN with the latest real k), plausible
 *           commands for the latest real k, `end`/`fault_hold`/`fault_done` events, then a flood
 *           of --flood invalid commands; print what was written and matched as one JSON line.
 *
 * Cyclone is configured only through CYCLONEDDS_URI (tests/cyclone/loopback.xml: 127.0.0.1, no
 * multicast, unicast peers); without it this program refuses to start, because Cyclone's
 * defaults multicast on every interface. Every wait is bounded by --seconds.
 * Exit: 0 done, 1 no session seen in time or a DDS call failed, 2 bad arguments. */
#define _POSIX_C_SOURCE 200809L /* clock_gettime */
#include <dds/dds.h>
#include <errno.h>
#include <inttypes.h>
#include <limits.h>
#include <math.h>
#include <signal.h>
#include <stdbool.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "doblab.h"

static volatile sig_atomic_t g_stop = 0;
static void on_signal(int sig) {
  (void)sig;
  g_stop = 1;
}

static int64_t now_ns(void) {
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return (int64_t)ts.tv_sec * 1000000000LL + ts.tv_nsec;
}

static void usage_error(const char *what) {
  fprintf(stderr,
          "doblab_outsider: %s\n"
          "usage: doblab_outsider listen|idle|forge --domain N (0-232) [--seconds S (1-600, default 30)]\n"
          "       [--after-k K (listen: >= 0, default 0)] [--flood N (forge: 0-1000000, default 50000)]\n"
          "       [--copy-tag ROLE (forge: claim ROLE in the session's peer tag; shows the trust check is\n"
          "        a consistency guard, not security: docs/topics.md)]\n",
          what);
  exit(2);
}

static long long parse_int(const char *flag, const char *text, long long lo, long long hi) {
  char *end = NULL;
  errno = 0;
  const long long v = strtoll(text, &end, 10);
  if (errno != 0 || end == text || *end != '\0' || v < lo || v > hi) {
    char msg[256];
    snprintf(msg, sizeof msg, "%s: '%s' is not an integer in [%lld, %lld]", flag, text, lo, hi);
    usage_error(msg);
  }
  return v;
}

/* JSON string, escaped (names and modes come off the wire). */
static void json_str(FILE *f, const char *s) {
  fputc('"', f);
  for (const unsigned char *p = (const unsigned char *)(s ? s : ""); *p; ++p) {
    if (*p == '"' || *p == '\\')
      fprintf(f, "\\%c", *p);
    else if (*p < 0x20)
      fprintf(f, "\\u%04x", *p);
    else
      fputc(*p, f);
  }
  fputc('"', f);
}

/* FNV-1a 64 of the scenario text, 16 hex digits: what Session.digest must be. */
static void fnv1a64(const char *s, char out[17]) {
  uint64_t h = 0xcbf29ce484222325ULL;
  for (const unsigned char *p = (const unsigned char *)(s ? s : ""); *p; ++p) {
    h ^= *p;
    h *= 0x100000001b3ULL;
  }
  snprintf(out, 17, "%016" PRIx64, h);
}

static dds_entity_t must(dds_entity_t e, const char *what) {
  if (e < 0) {
    fprintf(stderr, "doblab_outsider: %s failed: %s\n", what, dds_strretcode(e));
    exit(1);
  }
  return e;
}

static void xcdr1(dds_qos_t *q) {
  const dds_data_representation_id_t r[] = {DDS_DATA_REPRESENTATION_XCDR1};
  dds_qset_data_representation(q, 1, r);
}

/* ---- the session ---- */

struct session {
  bool have;
  uint64_t run_id;
  char name[128], mode[32], digest[32], partition[64], state[32];
  int64_t samples, k;
  double sample_time;
  bool digest_ok;     /* digest == FNV-1a 64 of scenario */
  bool partition_ok;  /* partition == "doblab." + run id as 16 lower-case hex digits */
  bool scenario_json; /* scenario text starts as a JSON object */
  long received;      /* Session samples of this run */
  dds_entity_t progress_rd; /* doblab/progress in the run's partition, once the session is known */
  long progress_received;   /* Progress samples of this run */
  int64_t progress_last_k;
};

static void copy(char *dst, size_t n, const char *src) { snprintf(dst, n, "%s", src ? src : ""); }

/* Takes the announcements; the first run seen is ours, later samples of it update k/state. */
static void take_sessions(dds_entity_t rd, struct session *s) {
  void *buf[16] = {NULL};
  dds_sample_info_t info[16];
  for (;;) {
    const dds_return_t n = dds_take(rd, buf, info, 16, 16);
    if (n <= 0) return;
    for (int i = 0; i < n; ++i) {
      if (!info[i].valid_data) continue;
      const doblab_msg_Session *m = buf[i];
      if (s->have && m->run_id != s->run_id) continue;
      if (!s->have) {
        s->have = true;
        s->run_id = m->run_id;
        copy(s->name, sizeof s->name, m->name);
        copy(s->mode, sizeof s->mode, m->mode);
        copy(s->digest, sizeof s->digest, m->digest);
        copy(s->partition, sizeof s->partition, m->partition);
        s->samples = m->samples;
        s->sample_time = m->sample_time;
        char d[17], p[64];
        fnv1a64(m->scenario, d);
        s->digest_ok = strcmp(d, m->digest ? m->digest : "") == 0;
        snprintf(p, sizeof p, "doblab.%016" PRIx64, m->run_id);
        s->partition_ok = strcmp(p, s->partition) == 0;
        s->scenario_json = m->scenario && m->scenario[0] == '{';
      }
      if (m->k > s->k) s->k = m->k; /* 0 at the start, the last k when finished */
      copy(s->state, sizeof s->state, m->state);
      ++s->received;
    }
    dds_return_loan(rd, buf, n);
  }
}

static dds_entity_t session_reader(dds_entity_t pp) {
  const dds_entity_t topic = must(dds_create_topic(pp, &doblab_msg_Session_desc, "doblab/session", NULL, NULL), "session topic");
  dds_qos_t *q = dds_create_qos();
  dds_qset_reliability(q, DDS_RELIABILITY_RELIABLE, DDS_MSECS(100));
  dds_qset_durability(q, DDS_DURABILITY_TRANSIENT_LOCAL);
  dds_qset_history(q, DDS_HISTORY_KEEP_LAST, 64);
  xcdr1(q);
  const dds_entity_t rd = must(dds_create_reader(pp, topic, q, NULL), "session reader"); /* default partition */
  dds_delete_qos(q);
  return rd;
}

static dds_entity_t partition_entity(dds_entity_t pp, const char *partition, bool publisher) {
  dds_qos_t *q = dds_create_qos();
  dds_qset_partition1(q, partition);
  const dds_entity_t e = publisher ? dds_create_publisher(pp, q, NULL) : dds_create_subscriber(pp, q, NULL);
  dds_delete_qos(q);
  return must(e, publisher ? "publisher in the run's partition" : "subscriber in the run's partition");
}

/* doblab/progress (docs/topics.md): in the run's partition, best-effort, volatile, keep-last 1. */
static dds_entity_t progress_reader(dds_entity_t pp, const char *partition) {
  const dds_entity_t sub = partition_entity(pp, partition, false);
  const dds_entity_t topic = must(dds_create_topic(pp, &doblab_msg_Progress_desc, "doblab/progress", NULL, NULL), "progress topic");
  dds_qos_t *q = dds_create_qos();
  dds_qset_reliability(q, DDS_RELIABILITY_BEST_EFFORT, 0);
  dds_qset_history(q, DDS_HISTORY_KEEP_LAST, 1);
  xcdr1(q);
  const dds_entity_t rd = must(dds_create_reader(sub, topic, q, NULL), "progress reader");
  dds_delete_qos(q);
  return rd;
}

/* Takes the plant's progress: k only grows. */
static void take_progress(struct session *s) {
  void *buf[16] = {NULL};
  dds_sample_info_t info[16];
  dds_return_t n;
  while (s->progress_rd > 0 && (n = dds_take(s->progress_rd, buf, info, 16, 16)) > 0) {
    for (int i = 0; i < n; ++i) {
      const doblab_msg_Progress *m = buf[i];
      if (!info[i].valid_data || m->run_id != s->run_id) continue;
      ++s->progress_received;
      s->progress_last_k = m->k;
      if (m->k > s->k) s->k = m->k;
    }
    dds_return_loan(s->progress_rd, buf, n);
  }
}

/* Waits (bounded) for a session, then (progress) until its k reaches after_k or it finished. */
static bool await_session(dds_entity_t pp, dds_entity_t rd, struct session *s, int64_t after_k, bool progress,
                          int64_t deadline) {
  while (!g_stop && now_ns() < deadline) {
    take_sessions(rd, s);
    if (s->have && progress && s->progress_rd <= 0) s->progress_rd = progress_reader(pp, s->partition);
    take_progress(s);
    if (s->have && (s->k >= after_k || strcmp(s->state, "finished") == 0)) return true;
    dds_sleepfor(DDS_MSECS(2));
  }
  return false;
}

/* ---- listen ---- */

struct ks {
  long samples;
  int64_t first_k, last_k;
};
static void ks_add(struct ks *c, int64_t k) {
  if (c->samples == 0 || k < c->first_k) c->first_k = k;
  if (c->samples == 0 || k > c->last_k) c->last_k = k;
  ++c->samples;
}
static void ks_print(const char *topic, const char *unit, const struct ks *c, long batches) {
  printf("{\"topic\":\"%s\",\"%s\":%ld,\"first_k\":%" PRId64 ",\"last_k\":%" PRId64, topic, unit, c->samples,
         c->samples ? c->first_k : -1, c->samples ? c->last_k : -1);
  if (batches >= 0) printf(",\"batches\":%ld", batches);
  printf("}\n");
}

#define MAX_KINDS 32
struct kinds {
  int n;
  char name[MAX_KINDS][32];
  long count[MAX_KINDS];
};
static void kinds_add(struct kinds *ks, const char *source, const char *kind) {
  char key[32];
  snprintf(key, sizeof key, "%s:%s", source ? source : "", kind ? kind : "");
  for (int i = 0; i < ks->n; ++i)
    if (strcmp(ks->name[i], key) == 0) {
      ++ks->count[i];
      return;
    }
  if (ks->n < MAX_KINDS) {
    copy(ks->name[ks->n], sizeof ks->name[0], key);
    ks->count[ks->n++] = 1;
  }
}

static dds_entity_t reader(dds_entity_t pp, dds_entity_t sub, const dds_topic_descriptor_t *desc, const char *name,
                           bool record) {
  const dds_entity_t topic = must(dds_create_topic(pp, desc, name, NULL, NULL), name);
  dds_qos_t *q = dds_create_qos();
  dds_qset_ignorelocal(q, DDS_IGNORELOCAL_PARTICIPANT); /* the forger follows the real states only */
  if (record) { /* telemetry, controller_status, event: reliable, transient-local (late joiner) */
    dds_qset_reliability(q, DDS_RELIABILITY_RELIABLE, DDS_MSECS(100));
    dds_qset_durability(q, DDS_DURABILITY_TRANSIENT_LOCAL);
    dds_qset_history(q, DDS_HISTORY_KEEP_ALL, 0);
  } else { /* state, command: best-effort works with every loop QoS */
    dds_qset_reliability(q, DDS_RELIABILITY_BEST_EFFORT, 0);
    dds_qset_history(q, DDS_HISTORY_KEEP_LAST, 256);
  }
  xcdr1(q);
  const dds_entity_t rd = must(dds_create_reader(sub, topic, q, NULL), name);
  dds_delete_qos(q);
  return rd;
}

static int listen_mode(dds_entity_t pp, int64_t after_k, int64_t deadline) {
  const dds_entity_t srd = session_reader(pp);
  struct session s = {0};
  if (!await_session(pp, srd, &s, after_k, true, deadline)) {
    printf("{\"mode\":\"listen\",\"error\":\"no session reached k >= %" PRId64 " in time\",\"session_seen\":%s}\n", after_k,
           s.have ? "true" : "false");
    return 1;
  }
  const int64_t joined_at_k = s.k;
  const dds_entity_t sub = partition_entity(pp, s.partition, false);
  const dds_entity_t tel = reader(pp, sub, &doblab_msg_Telemetry_desc, "doblab/telemetry", true);
  const dds_entity_t cst = reader(pp, sub, &doblab_msg_ControllerStatus_desc, "doblab/controller_status", true);
  const dds_entity_t evt = reader(pp, sub, &doblab_msg_Event_desc, "doblab/event", true);
  const dds_entity_t sta = reader(pp, sub, &doblab_msg_State_desc, "doblab/state", false);
  const dds_entity_t cmd = reader(pp, sub, &doblab_msg_Command_desc, "doblab/command", false);

  struct ks tel_k = {0}, cst_k = {0}, sta_k = {0}, cmd_k = {0};
  long tel_batches = 0, cst_batches = 0;
  struct kinds kinds = {0};
  bool plant_end = false, controller_end = false;
  int64_t finished_at = -1;
  void *buf[64];
  dds_sample_info_t info[64];
  /* Until both end records are in after the session says finished (+0.3 s for stragglers), or
   * 2 s past finished, or the deadline. */
  while (!g_stop && now_ns() < deadline) {
    take_sessions(srd, &s);
    take_progress(&s);
    if (finished_at < 0 && strcmp(s.state, "finished") == 0) finished_at = now_ns();
    if (finished_at >= 0) {
      const int64_t since = now_ns() - finished_at;
      if ((plant_end && controller_end && since > 300000000LL) || since > 2000000000LL) break;
    }
    bool any = false;
    dds_return_t n;
    memset(buf, 0, sizeof buf);
    while ((n = dds_take(tel, buf, info, 64, 64)) > 0) {
      for (int i = 0; i < n; ++i) {
        if (!info[i].valid_data) continue;
        const doblab_msg_Telemetry *m = buf[i];
        ++tel_batches;
        for (uint32_t j = 0; j < m->samples._length; ++j) ks_add(&tel_k, m->samples._buffer[j].k);
      }
      dds_return_loan(tel, buf, n);
      any = true;
    }
    while ((n = dds_take(cst, buf, info, 64, 64)) > 0) {
      for (int i = 0; i < n; ++i) {
        if (!info[i].valid_data) continue;
        const doblab_msg_ControllerStatus *m = buf[i];
        ++cst_batches;
        for (uint32_t j = 0; j < m->samples._length; ++j) ks_add(&cst_k, m->samples._buffer[j].k);
      }
      dds_return_loan(cst, buf, n);
      any = true;
    }
    while ((n = dds_take(evt, buf, info, 64, 64)) > 0) {
      for (int i = 0; i < n; ++i) {
        if (!info[i].valid_data) continue;
        const doblab_msg_Event *m = buf[i];
        kinds_add(&kinds, m->source, m->kind);
        if (m->kind && strcmp(m->kind, "end") == 0 && m->source) {
          if (strcmp(m->source, "plant") == 0) plant_end = true;
          if (strcmp(m->source, "controller") == 0) controller_end = true;
        }
      }
      dds_return_loan(evt, buf, n);
      any = true;
    }
    while ((n = dds_take(sta, buf, info, 64, 64)) > 0) {
      for (int i = 0; i < n; ++i)
        if (info[i].valid_data) ks_add(&sta_k, ((const doblab_msg_State *)buf[i])->k);
      dds_return_loan(sta, buf, n);
      any = true;
    }
    while ((n = dds_take(cmd, buf, info, 64, 64)) > 0) {
      for (int i = 0; i < n; ++i)
        if (info[i].valid_data) ks_add(&cmd_k, ((const doblab_msg_Command *)buf[i])->k);
      dds_return_loan(cmd, buf, n);
      any = true;
    }
    if (!any) dds_sleepfor(DDS_MSECS(2));
  }
  printf("{\"topic\":\"doblab/session\",\"samples\":%ld,\"run_id\":\"%016" PRIx64 "\",\"name\":", s.received, s.run_id);
  json_str(stdout, s.name);
  printf(",\"mode\":");
  json_str(stdout, s.mode);
  printf(",\"partition\":");
  json_str(stdout, s.partition);
  printf(",\"state\":");
  json_str(stdout, s.state);
  printf(",\"k\":%" PRId64 ",\"samples_in_run\":%" PRId64 ",\"sample_time\":%.17g,\"joined_at_k\":%" PRId64
         ",\"digest_ok\":%s,\"partition_ok\":%s,\"scenario_json\":%s}\n",
         s.k, s.samples, s.sample_time, joined_at_k, s.digest_ok ? "true" : "false", s.partition_ok ? "true" : "false",
         s.scenario_json ? "true" : "false");
  printf("{\"topic\":\"doblab/progress\",\"samples\":%ld,\"last_k\":%" PRId64 "}\n", s.progress_received,
         s.progress_received ? s.progress_last_k : -1);
  ks_print("doblab/telemetry", "plant_samples", &tel_k, tel_batches);
  ks_print("doblab/controller_status", "controller_samples", &cst_k, cst_batches);
  ks_print("doblab/state", "samples", &sta_k, -1);
  ks_print("doblab/command", "samples", &cmd_k, -1);
  printf("{\"topic\":\"doblab/event\",\"kinds\":{");
  for (int i = 0; i < kinds.n; ++i) {
    if (i) printf(",");
    json_str(stdout, kinds.name[i]);
    printf(":%ld", kinds.count[i]);
  }
  printf("},\"plant_end\":%s,\"controller_end\":%s}\n", plant_end ? "true" : "false", controller_end ? "true" : "false");
  return 0;
}

/* ---- forge ---- */

struct forger {
  dds_entity_t state, command, event, real_states;
  long written_state, written_command, written_event, failed;
  int64_t latest_k; /* the newest real state seen (or the session's progress) */
  long real_states_seen;
};

static dds_entity_t writer(dds_entity_t pp, dds_entity_t pub, const dds_topic_descriptor_t *desc, const char *name,
                           bool transient_local, dds_duration_t deadline) {
  const dds_entity_t topic = must(dds_create_topic(pp, desc, name, NULL, NULL), name);
  dds_qos_t *q = dds_create_qos();
  /* Reliable matches best-effort and reliable readers alike; a short blocking time keeps the
   * flood bounded when a reliable reader pushes back. */
  dds_qset_reliability(q, DDS_RELIABILITY_RELIABLE, DDS_MSECS(10));
  dds_qset_history(q, DDS_HISTORY_KEEP_LAST, transient_local ? 1000 : 64);
  if (transient_local) dds_qset_durability(q, DDS_DURABILITY_TRANSIENT_LOCAL);
  /* Realtime loop readers request deadline = watchdog horizon >= T_s: offer T_s to match. */
  if (deadline > 0) dds_qset_deadline(q, deadline);
  xcdr1(q);
  const dds_entity_t wr = must(dds_create_writer(pub, topic, q, NULL), name);
  dds_delete_qos(q);
  return wr;
}

static void count(struct forger *f, dds_return_t rc, long *ok) {
  if (rc == DDS_RETCODE_OK)
    ++*ok;
  else
    ++f->failed;
}

static void forge_state(struct forger *f, int64_t k, double q) {
  doblab_msg_State st = {.axis = 0, .k = k, .t_k = 0.0, .q = q, .v = 0.0, .stamp_ns = now_ns()};
  count(f, dds_write(f->state, &st), &f->written_state);
}

static void forge_command(struct forger *f, uint32_t axis, int64_t k, double current) {
  doblab_msg_Command c = {.axis = axis, .k = k, .current = current, .state_stamp_ns = 0, .stamp_ns = now_ns()};
  count(f, dds_write(f->command, &c), &f->written_command);
}

static void forge_event(struct forger *f, const char *source, const char *kind, const char *detail) {
  doblab_msg_Event e = {.axis = 0, .k = f->latest_k, .stamp_ns = now_ns()};
  e.source = (char *)source;
  e.kind = (char *)kind;
  e.detail = (char *)detail;
  count(f, dds_write(f->event, &e), &f->written_event);
}

static void follow_real_states(struct forger *f) {
  void *buf[64] = {NULL};
  dds_sample_info_t info[64];
  dds_return_t n;
  while ((n = dds_take(f->real_states, buf, info, 64, 64)) > 0) {
    for (int i = 0; i < n; ++i) {
      if (!info[i].valid_data) continue;
      const doblab_msg_State *st = buf[i];
      ++f->real_states_seen;
      if (st->k > f->latest_k && st->k < 1000000000LL) f->latest_k = st->k;
    }
    dds_return_loan(f->real_states, buf, n);
  }
}

static int32_t matched(dds_entity_t wr) {
  dds_publication_matched_status_t st;
  return dds_get_publication_matched_status(wr, &st) == DDS_RETCODE_OK ? (int32_t)st.current_count : -1;
}

static int forge_mode(dds_entity_t domain_pp, int domain, long flood, const char *copy_tag, int64_t deadline) {
  const dds_entity_t srd = session_reader(domain_pp);
  struct session s = {0};
  if (!await_session(domain_pp, srd, &s, 0, false, deadline)) {
    printf("{\"mode\":\"forge\",\"error\":\"no session seen in time\"}\n");
    return 1;
  }
  /* The forging participant: a stranger (no user data), or with --copy-tag one that claims a
   * role in the session by copying its peer tag (docs/topics.md: such a stranger is believed). */
  dds_entity_t pp = domain_pp;
  if (copy_tag) {
    char tag[256];
    snprintf(tag, sizeof tag, "doblab/1;role=%s;run=%016" PRIx64 ";digest=%s", copy_tag, s.run_id, s.digest);
    dds_qos_t *q = dds_create_qos();
    dds_qset_userdata(q, tag, strlen(tag));
    pp = must(dds_create_participant((dds_domainid_t)domain, q, NULL), "participant with a copied tag");
    dds_delete_qos(q);
  }
  const bool realtime = strcmp(s.mode, "realtime") == 0;
  const dds_duration_t dl = realtime ? (dds_duration_t)llround(s.sample_time * 1e9) : 0;
  const dds_entity_t pub = partition_entity(pp, s.partition, true);
  const dds_entity_t sub = partition_entity(pp, s.partition, false);
  struct forger f = {0};
  f.latest_k = s.k;
  f.state = writer(pp, pub, &doblab_msg_State_desc, "doblab/state", false, dl);
  f.command = writer(pp, pub, &doblab_msg_Command_desc, "doblab/command", false, dl);
  f.event = writer(pp, pub, &doblab_msg_Event_desc, "doblab/event", true, 0);
  f.real_states = reader(pp, sub, &doblab_msg_State_desc, "doblab/state", false);

  /* Until the controller's state reader, the plant's command reader and an event reader match. */
  const int64_t match_deadline = now_ns() + 10000000000LL < deadline ? now_ns() + 10000000000LL : deadline;
  while (!g_stop && now_ns() < match_deadline && (matched(f.state) < 1 || matched(f.command) < 1 || matched(f.event) < 1))
    dds_sleepfor(DDS_MSECS(5));
  const int32_t m_state = matched(f.state), m_command = matched(f.command), m_event = matched(f.event);

  /* The repertoire: far-past/far-future/-1 states, forged `end` and fault events. */
  follow_real_states(&f);
  forge_state(&f, -1, 0.0);
  forge_state(&f, INT64_MIN, 0.0);
  forge_state(&f, 1000000000000LL, 0.0);
  forge_event(&f, "plant", "end", "{\"samples\": 1}");
  forge_event(&f, "controller", "end", "{\"steps\": 1}");
  forge_event(&f, "plant", "fault_hold", "{\"step\": 0, \"fault\": 0, \"action\": \"stop\", \"node\": \"controller\", \"t\": 0}");
  forge_event(&f, "launcher", "fault_done", "{\"step\": 0, \"pid\": 1}");
  /* About a second at the head of the real loop: NaN states and finite states for the newest
   * real k (the resend path), plausible commands answering it before the real controller does. */
  for (int i = 0; i < 200 && !g_stop && now_ns() < deadline; ++i) {
    follow_real_states(&f);
    const int64_t k = f.latest_k < 0 ? 0 : f.latest_k;
    forge_state(&f, k, NAN);
    forge_state(&f, k + 1, 0.5);
    forge_command(&f, 0, k, 5.0);
    forge_command(&f, 0, k + 1, 0.5);
    dds_sleepfor(DDS_MSECS(5));
  }
  /* The flood: invalid commands (k = -1 or far ahead, NaN, wrong axes). Its span in the real
   * loop's k and in wall time is reported, to compare the loop inside and outside it. */
  follow_real_states(&f);
  const int64_t flood_from_k = f.latest_k, flood_t0 = now_ns();
  for (long i = 0; i < flood && !g_stop && now_ns() < deadline; ++i)
    forge_command(&f, (uint32_t)(i % 3), (i % 2) ? -1 : f.latest_k + 7, (i % 2) ? 1.0 : NAN);
  const double flood_ms = (double)(now_ns() - flood_t0) / 1e6;
  follow_real_states(&f);
  const int64_t flood_to_k = f.latest_k;
  forge_event(&f, "plant", "end", "{\"samples\": 2}");
  /* Let the reliable events reach the readers (bounded) before the participant goes. */
  const dds_return_t acked = dds_wait_for_acks(f.event, DDS_SECS(2));
  printf("{\"mode\":\"forge\",\"run_id\":\"%016" PRIx64 "\",\"partition\":", s.run_id);
  json_str(stdout, s.partition);
  printf(",\"session_mode\":");
  json_str(stdout, s.mode);
  printf(",\"copied_tag\":%s,\"matched\":{\"state\":%d,\"command\":%d,\"event\":%d},"
         "\"written\":{\"state\":%ld,\"command\":%ld,\"event\":%ld},\"failed\":%ld,\"real_states_seen\":%ld,"
         "\"latest_k\":%" PRId64 ",\"flood\":{\"from_k\":%" PRId64 ",\"to_k\":%" PRId64 ",\"ms\":%.1f},"
         "\"events_acked\":%s}\n",
         copy_tag ? "true" : "false", m_state, m_command, m_event, f.written_state, f.written_command, f.written_event,
         f.failed, f.real_states_seen, f.latest_k, flood_from_k, flood_to_k, flood_ms,
         acked == DDS_RETCODE_OK ? "true" : "false");
  if (pp != domain_pp) dds_delete(pp);
  return 0;
}

int main(int argc, char **argv) {
  if (argc < 2) usage_error("no mode given");
  const char *mode = argv[1];
  if (strcmp(mode, "listen") != 0 && strcmp(mode, "idle") != 0 && strcmp(mode, "forge") != 0)
    usage_error("mode must be listen, idle or forge");
  long long domain = -1, seconds = 30, after_k = 0, flood = 50000;
  const char *copy_tag = NULL;
  for (int i = 2; i < argc; ++i) {
    if (i + 1 >= argc) usage_error("every option takes a value");
    const char *flag = argv[i], *value = argv[++i];
    if (strcmp(flag, "--domain") == 0)
      domain = parse_int(flag, value, 0, 232);
    else if (strcmp(flag, "--seconds") == 0)
      seconds = parse_int(flag, value, 1, 600);
    else if (strcmp(flag, "--after-k") == 0)
      after_k = parse_int(flag, value, 0, INT64_MAX);
    else if (strcmp(flag, "--flood") == 0)
      flood = parse_int(flag, value, 0, 1000000);
    else if (strcmp(flag, "--copy-tag") == 0) {
      if (strcmp(value, "plant") != 0 && strcmp(value, "controller") != 0 && strcmp(value, "launcher") != 0)
        usage_error("--copy-tag: expected plant, controller or launcher");
      copy_tag = value;
    } else {
      char msg[128];
      snprintf(msg, sizeof msg, "unknown option '%s'", flag);
      usage_error(msg);
    }
  }
  if (domain < 0) usage_error("--domain is required");
  const char *uri = getenv("CYCLONEDDS_URI");
  if (!uri || !*uri) {
    fprintf(stderr, "doblab_outsider: CYCLONEDDS_URI is not set: give a loopback-only Cyclone config "
                    "(tests/cyclone/loopback.xml); Cyclone's defaults multicast on every interface\n");
    return 2;
  }
  signal(SIGTERM, on_signal);
  signal(SIGINT, on_signal);
  const int64_t deadline = now_ns() + seconds * 1000000000LL;
  const dds_entity_t pp = must(dds_create_participant((dds_domainid_t)domain, NULL, NULL), "participant");
  int rc = 0;
  if (strcmp(mode, "listen") == 0)
    rc = listen_mode(pp, after_k, deadline);
  else if (strcmp(mode, "forge") == 0)
    rc = forge_mode(pp, (int)domain, flood, copy_tag, deadline);
  else {
    while (!g_stop && now_ns() < deadline) dds_sleepfor(DDS_MSECS(20));
    printf("{\"mode\":\"idle\",\"stopped_by_signal\":%s}\n", g_stop ? "true" : "false");
  }
  fflush(stdout);
  dds_delete(DDS_CYCLONEDDS_HANDLE);
  return rc;
}
