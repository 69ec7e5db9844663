/* hil-relay: the VM's end of the TCP carriage for the HIL robot-loop test (tests/hil/loop.sh).
 *
 *   hil-relay <listen-port> <serial-device>      e.g. hil-relay 7700 /dev/vport0p1
 *
 * The VM has no network device. The edge connects to 127.0.0.1:<listen-port> here; every TCP
 * connection accepted gets a fresh connection number (never reused) and travels over the
 * virtio-serial port as records; the host's end (tests/hil/loop_host.py) opens one fresh TCP
 * connection to the server per number. A record is
 *
 *   'G' <type> <conn: u32 big-endian> <len: u32 big-endian> <len bytes>
 *
 *   'O' open       VM -> host: a new connection (len 0)
 *   'D' data       both ways
 *   'C' close      both ways: the sender's socket reached EOF (the receiver shuts down its
 *                  socket's write side once its buffered data is written: a TCP half-close)
 *   'R' reset      both ways: the sender's socket failed or was refused; the receiver resets
 *                  its socket (RST) and forgets the number
 *
 * A connection number is forgotten once both directions are closed or on a reset, and records
 * naming a number that is not (or no longer) open are discarded: a reconnect is a new number, so
 * no byte of an old connection can ever reach a new one. A corrupt record stream (bad magic or
 * type, oversized length) ends the relay with status 3: the carriage cannot resynchronise and
 * must not guess. Static, libc only: aarch64-linux-gnu-gcc -static -O2.
 */
#define _GNU_SOURCE
#include <errno.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <signal.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/socket.h>
#include <unistd.h>

#define MAX_CONNS 32
#define CHUNK 16384
#define MAX_RECORD (1u << 20)
#define HDR 10

struct conn {
  int fd; /* -1: slot free */
  uint32_t id;
  char* out; /* bytes from the host still to be written to fd */
  size_t out_len, out_cap;
  int rd_eof;   /* our socket reached EOF, 'C' sent */
  int peer_eof; /* 'C' received: shut down the write side once out is empty */
  int wr_shut;  /* shutdown(SHUT_WR) done */
};

static struct conn conns[MAX_CONNS];
static int serial_fd = -1;
static uint32_t next_id = 1;
static unsigned long stats_opened, stats_stale_records, stats_bytes_up, stats_bytes_down;
static volatile sig_atomic_t stop;

static void on_term(int sig) {
  (void)sig;
  stop = 1;
}

static void die(const char* what) {
  fprintf(stderr, "hil-relay: %s: %s\n", what, strerror(errno));
  exit(2);
}

/* The serial port is written blocking, a whole record at a time: the host's end never blocks
 * (it buffers), so this always completes. */
static void serial_write_all(const void* p, size_t n) {
  const char* c = p;
  while (n > 0) {
    ssize_t w = write(serial_fd, c, n);
    if (w < 0) {
      if (errno == EINTR || errno == EAGAIN) {
        struct pollfd pf = {serial_fd, POLLOUT, 0};
        poll(&pf, 1, 100);
        continue;
      }
      die("write to the serial port");
    }
    c += w;
    n -= (size_t)w;
  }
}

static void put32(unsigned char* p, uint32_t v) {
  p[0] = (unsigned char)(v >> 24);
  p[1] = (unsigned char)(v >> 16);
  p[2] = (unsigned char)(v >> 8);
  p[3] = (unsigned char)v;
}

static void send_record(char type, uint32_t id, const void* data, uint32_t len) {
  unsigned char h[HDR];
  h[0] = 'G';
  h[1] = (unsigned char)type;
  put32(h + 2, id);
  put32(h + 6, len);
  serial_write_all(h, HDR);
  if (len > 0) serial_write_all(data, len);
}

static struct conn* find(uint32_t id) {
  for (int i = 0; i < MAX_CONNS; ++i) {
    if (conns[i].fd >= 0 && conns[i].id == id) return &conns[i];
  }
  return NULL;
}

static void forget(struct conn* c, int reset) {
  if (reset) {
    struct linger l = {1, 0}; /* close with RST: the peer sees a failed connection */
    setsockopt(c->fd, SOL_SOCKET, SO_LINGER, &l, sizeof l);
  }
  close(c->fd);
  free(c->out);
  memset(c, 0, sizeof *c);
  c->fd = -1;
}

static void accept_one(int lfd) {
  int fd = accept4(lfd, NULL, NULL, SOCK_NONBLOCK | SOCK_CLOEXEC);
  if (fd < 0) return;
  struct conn* c = NULL;
  for (int i = 0; i < MAX_CONNS && !c; ++i) {
    if (conns[i].fd < 0) c = &conns[i];
  }
  if (!c) {
    close(fd);
    return;
  }
  int one = 1;
  setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
  c->fd = fd;
  c->id = next_id++;
  ++stats_opened;
  send_record('O', c->id, NULL, 0);
  fprintf(stderr, "hil-relay: connection %u opened\n", c->id);
}

/* Reads what the socket has and sends it on; EOF -> 'C', error -> 'R'. */
static void pump_up(struct conn* c) {
  char buf[CHUNK];
  ssize_t n = read(c->fd, buf, sizeof buf);
  if (n > 0) {
    stats_bytes_up += (unsigned long)n;
    send_record('D', c->id, buf, (uint32_t)n);
  } else if (n == 0) {
    c->rd_eof = 1;
    send_record('C', c->id, NULL, 0);
    fprintf(stderr, "hil-relay: connection %u: EOF from the edge\n", c->id);
    if (c->wr_shut) forget(c, 0);
  } else if (errno != EAGAIN && errno != EINTR) {
    fprintf(stderr, "hil-relay: connection %u: %s (reset)\n", c->id, strerror(errno));
    send_record('R', c->id, NULL, 0);
    forget(c, 1);
  }
}

/* Writes buffered host data to the socket; after the host's 'C', half-closes it. */
static void pump_down(struct conn* c) {
  while (c->out_len > 0) {
    ssize_t w = send(c->fd, c->out, c->out_len, MSG_NOSIGNAL);
    if (w < 0) {
      if (errno == EAGAIN || errno == EINTR) return;
      fprintf(stderr, "hil-relay: connection %u: write: %s (reset)\n", c->id, strerror(errno));
      send_record('R', c->id, NULL, 0);
      forget(c, 1);
      return;
    }
    memmove(c->out, c->out + w, c->out_len - (size_t)w);
    c->out_len -= (size_t)w;
  }
  if (c->peer_eof && !c->wr_shut) {
    shutdown(c->fd, SHUT_WR);
    c->wr_shut = 1;
    if (c->rd_eof) forget(c, 0);
  }
}

static void on_record(char type, uint32_t id, const char* data, uint32_t len) {
  struct conn* c = find(id);
  if (!c) {
    ++stats_stale_records; /* an old connection's bytes: never delivered */
    return;
  }
  switch (type) {
    case 'D':
      if (c->peer_eof) return;
      if (c->out_len + len > c->out_cap) {
        c->out_cap = (c->out_len + len) * 2;
        c->out = realloc(c->out, c->out_cap);
        if (!c->out) die("out of memory");
      }
      memcpy(c->out + c->out_len, data, len);
      c->out_len += len;
      stats_bytes_down += len;
      pump_down(c);
      break;
    case 'C':
      c->peer_eof = 1;
      fprintf(stderr, "hil-relay: connection %u: EOF from the server\n", id);
      pump_down(c);
      break;
    case 'R':
      fprintf(stderr, "hil-relay: connection %u: reset by the host\n", id);
      forget(c, 1);
      break;
    default:
      break;
  }
}

static uint32_t get32(const unsigned char* p) {
  return (uint32_t)p[0] << 24 | (uint32_t)p[1] << 16 | (uint32_t)p[2] << 8 | p[3];
}

int main(int argc, char** argv) {
  if (argc != 3) {
    fprintf(stderr, "usage: hil-relay <listen-port> <serial-device>\n");
    return 1;
  }
  signal(SIGPIPE, SIG_IGN);
  signal(SIGTERM, on_term);
  setvbuf(stderr, NULL, _IOLBF, 0);
  for (int i = 0; i < MAX_CONNS; ++i) conns[i].fd = -1;
  serial_fd = open(argv[2], O_RDWR | O_CLOEXEC);
  if (serial_fd < 0) die(argv[2]);
  int lfd = socket(AF_INET, SOCK_STREAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
  if (lfd < 0) die("socket");
  int one = 1;
  setsockopt(lfd, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
  struct sockaddr_in a;
  memset(&a, 0, sizeof a);
  a.sin_family = AF_INET;
  a.sin_port = htons((uint16_t)atoi(argv[1]));
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  if (bind(lfd, (struct sockaddr*)&a, sizeof a) < 0) die("bind");
  if (listen(lfd, 8) < 0) die("listen");
  fprintf(stderr, "hil-relay: 127.0.0.1:%s <-> %s\n", argv[1], argv[2]);

  unsigned char* in = malloc(MAX_RECORD + HDR);
  size_t in_len = 0;
  if (!in) die("out of memory");
  while (!stop) {
    struct pollfd pf[2 + MAX_CONNS];
    int idx[MAX_CONNS];
    int n = 0;
    pf[n++] = (struct pollfd){lfd, POLLIN, 0};
    pf[n++] = (struct pollfd){serial_fd, POLLIN, 0};
    for (int i = 0; i < MAX_CONNS; ++i) {
      if (conns[i].fd < 0) continue;
      short ev = 0;
      if (!conns[i].rd_eof) ev |= POLLIN;
      if (conns[i].out_len > 0) ev |= POLLOUT;
      idx[n - 2] = i;
      pf[n++] = (struct pollfd){conns[i].fd, ev, 0};
    }
    if (poll(pf, (nfds_t)n, -1) < 0) {
      if (errno == EINTR) continue;
      die("poll");
    }
    if (pf[0].revents & POLLIN) accept_one(lfd);
    for (int k = 2; k < n; ++k) {
      struct conn* c = &conns[idx[k - 2]];
      if (c->fd != pf[k].fd) continue; /* freed meanwhile */
      if (pf[k].revents & POLLOUT) pump_down(c);
      if (c->fd == pf[k].fd && (pf[k].revents & (POLLIN | POLLHUP | POLLERR)) && !c->rd_eof)
        pump_up(c);
    }
    if (pf[1].revents & (POLLIN | POLLHUP)) {
      ssize_t r = read(serial_fd, in + in_len, MAX_RECORD + HDR - in_len);
      if (r < 0 && errno != EINTR && errno != EAGAIN) die("read from the serial port");
      if (r == 0) { /* the host's end is not connected (yet): nothing to read */
        usleep(20000);
        continue;
      }
      if (r > 0) in_len += (size_t)r;
      size_t off = 0;
      while (in_len - off >= HDR) {
        const unsigned char* h = in + off;
        const uint32_t len = get32(h + 6);
        if (h[0] != 'G' || !strchr("DCR", h[1]) || len > MAX_RECORD) {
          fprintf(stderr, "hil-relay: corrupt record stream (byte 0x%02x, type 0x%02x, len %u)\n",
                  h[0], h[1], len);
          return 3;
        }
        if (in_len - off < HDR + len) break;
        on_record((char)h[1], get32(h + 2), (const char*)h + HDR, len);
        off += HDR + len;
      }
      memmove(in, in + off, in_len - off);
      in_len -= off;
    }
  }
  /* tests/hil/loop.sh reads this line. */
  fprintf(stderr,
          "hil-relay: exit: %lu connections, %lu B up, %lu B down, %lu stale records dropped\n",
          stats_opened, stats_bytes_up, stats_bytes_down, stats_stale_records);
  return 0;
}
