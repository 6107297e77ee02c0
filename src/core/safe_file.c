/* Files the program writes and reads where someone else may have planted something: temp files
 * created under a fresh name with O_CREAT|O_EXCL|O_NOFOLLOW beside their final name and renamed
 * over it, scratch files unlinked at birth, the output folder's advisory lock, and reads that
 * accept only regular files of a bounded size.
 * mkstemp is not used: it creates files 0600, and restoring "0666 less umask" would mean reading
 * the umask, which only umask(2) does, by changing it process-wide. open(2) with 0666 applies the
 * umask itself; the random part of the name comes from getrandom(2). */
#define _GNU_SOURCE /* O_NOFOLLOW, O_CLOEXEC, getrandom under -std=c11 */
#include <dirent.h>
#include <errno.h>
#include <fcntl.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/random.h>
#include <sys/stat.h>
#include <unistd.h>

#include "core/internal.h"

static void random_tag(char out[9]) {
  static const char alphabet[] = "abcdefghijklmnopqrstuvwxyz0123456789";
  unsigned char r[8];
  if (getrandom(r, sizeof r, GRND_NONBLOCK) != (ssize_t)sizeof r) {
    /* no entropy yet (early boot): O_EXCL still keeps it safe, only guessable */
    unsigned long v = (unsigned long)getpid() * 2654435761u ^ (unsigned long)(size_t)out;
    for (int i = 0; i < 8; i++) { r[i] = (unsigned char)v; v = v * 6364136223846793005ul + 1442695040888963407ul; }
  }
  for (int i = 0; i < 8; i++) out[i] = alphabet[r[i] % 36];
  out[8] = 0;
}

daybake_status db_temp_open(const char *final_path, db_tempfile *t, daybake_error *err) {
  t->fd = -1;
  t->path[0] = 0;
  for (int attempt = 0; attempt < 64; attempt++) {
    char tag[9];
    random_tag(tag);
    int n = snprintf(t->path, sizeof t->path, "%s.%s.tmp", final_path, tag);
    if (n < 0 || (size_t)n >= sizeof t->path) {
      t->path[0] = 0;
      return db_fail(err, DAYBAKE_E_INVALID, "%s: path too long", final_path);
    }
    t->fd = open(t->path, O_RDWR | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0666);
    if (t->fd >= 0) return DAYBAKE_OK;
    if (errno != EEXIST) break;
  }
  int e = errno;
  t->path[0] = 0;
  return db_fail(err, DAYBAKE_E_IO, "%s: cannot create a temp file beside it: %s", final_path, strerror(e));
}

daybake_status db_temp_commit(db_tempfile *t, const char *final_path, daybake_error *err) {
  int bad = 0, e = 0;
  if (t->fd >= 0) {
    if (close(t->fd) != 0) { bad = 1; e = errno; }
    t->fd = -1;
  }
  /* rename replaces a symlink planted at final_path itself, never the file it points to */
  if (!bad && rename(t->path, final_path) != 0) { bad = 2; e = errno; }
  if (bad) {
    unlink(t->path);
    t->path[0] = 0;
    return db_fail(err, DAYBAKE_E_IO, "%s: %s: %s", final_path, bad == 1 ? "write failed" : "cannot rename into place",
                   strerror(e));
  }
  t->path[0] = 0;
  return DAYBAKE_OK;
}

void db_temp_discard(db_tempfile *t) {
  if (t->fd >= 0) close(t->fd);
  t->fd = -1;
  if (t->path[0]) unlink(t->path);
  t->path[0] = 0;
}

FILE *db_scratch_file(const char *near_path, daybake_error *err) {
  db_tempfile t;
  if (db_temp_open(near_path, &t, err) != DAYBAKE_OK) return NULL;
  unlink(t.path); /* nameless from here on: nothing to clean up, even after SIGKILL */
  FILE *f = fdopen(t.fd, "w+b");
  if (!f) {
    int e = errno;
    close(t.fd);
    db_fail(err, DAYBAKE_E_IO, "%s: cannot open a scratch file: %s", near_path, strerror(e));
  }
  return f;
}

daybake_status db_write_file_atomic(const char *path, const void *data, size_t size, daybake_error *err) {
  db_tempfile t;
  daybake_status s = db_temp_open(path, &t, err);
  if (s != DAYBAKE_OK) return s;
  const char *p = data;
  size_t left = size;
  while (left) {
    ssize_t w = write(t.fd, p, left);
    if (w < 0 && errno == EINTR) continue;
    if (w <= 0) {
      int e = w < 0 ? errno : ENOSPC;
      db_temp_discard(&t);
      return db_fail(err, DAYBAKE_E_IO, "%s: write failed: %s", path, strerror(e));
    }
    p += w;
    left -= (size_t)w;
  }
  return db_temp_commit(&t, path, err);
}

daybake_status db_open_regular(const char *path, int nofollow, long long max_bytes, int *fd_out, long long *size_out,
                               daybake_error *err) {
  *fd_out = -1;
  /* O_NONBLOCK: opening a FIFO for reading would otherwise wait for a writer */
  int fd = open(path, O_RDONLY | O_NONBLOCK | O_CLOEXEC | (nofollow ? O_NOFOLLOW : 0));
  if (fd < 0) {
    int e = errno;
    if (e == ELOOP && nofollow) return db_fail(err, DAYBAKE_E_IO, "%s: is a symbolic link (refused)", path);
    return db_fail(err, DAYBAKE_E_IO, "%s: cannot open: %s", path, strerror(e));
  }
  struct stat st;
  if (fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
    close(fd);
    return db_fail(err, DAYBAKE_E_IO, "%s: not a regular file (refused)", path);
  }
  if (max_bytes > 0 && (long long)st.st_size > max_bytes) {
    close(fd);
    return db_fail(err, DAYBAKE_E_INVALID, "%s: %lld bytes, more than the limit of %lld", path, (long long)st.st_size,
                   max_bytes);
  }
  int fl = fcntl(fd, F_GETFL);
  if (fl >= 0) fcntl(fd, F_SETFL, fl & ~O_NONBLOCK);
  *fd_out = fd;
  if (size_out) *size_out = (long long)st.st_size;
  return DAYBAKE_OK;
}

/* Byte-range locks (open file description locks: per open, so two bakes in one process exclude
 * each other too) on DIR/.daybake.lock, one 16-byte slot per frame of the day: bakes of disjoint
 * --frames ranges share a folder, overlapping ones do not. Each holder writes its PID into the
 * first slot of its range, where a refused bake reads it back. The file is removed only by a
 * holder that can then lock all of it (nobody else holds a part); a bake that locked a file
 * removed meanwhile notices (the name no longer leads to its inode) and tries again. */
#define LOCK_SLOT 16

static int lock_range(int fd, short type, long long first, long long last, int cmd, struct flock *fl) {
  memset(fl, 0, sizeof *fl);
  fl->l_type = type;
  fl->l_whence = SEEK_SET;
  fl->l_start = (off_t)(first * LOCK_SLOT);
  fl->l_len = last < 0 ? 0 : (off_t)((last - first + 1) * LOCK_SLOT);
  return fcntl(fd, cmd, fl);
}

/* Stale temp files: a bake killed (SIGKILL, power cut) leaves its NAME.xxxxxxxx.tmp files behind.
 * The next bake removes them, but only when it is alone in the folder: every bake holds a read
 * lock on SWEEP_BYTE (past any frame's slot) from its start; a bake that can take it for writing
 * holds the only one, and with it held, no frame slot is held by anybody else either (a bake
 * between its frame lock and SWEEP_BYTE waits, and makes no temp file before it passes), so each
 * temp name it finds belongs to a process that is gone. Symlinks are not followed. */
#define SWEEP_BYTE ((off_t)1 << 40)
#define SWEEP_DEPTH 16

static int lock_sweep(int fd, short type, int cmd) {
  struct flock fl;
  memset(&fl, 0, sizeof fl);
  fl.l_type = type;
  fl.l_whence = SEEK_SET;
  fl.l_start = SWEEP_BYTE;
  fl.l_len = 1;
  int r;
  do r = fcntl(fd, cmd, &fl);
  while (r != 0 && errno == EINTR);
  return r;
}

static int others_hold_frames(int fd) {
  struct flock fl;
  memset(&fl, 0, sizeof fl);
  fl.l_type = F_WRLCK;
  fl.l_whence = SEEK_SET;
  fl.l_len = SWEEP_BYTE;
  return fcntl(fd, F_OFD_GETLK, &fl) != 0 || fl.l_type != F_UNLCK;
}

/* NAME.xxxxxxxx.tmp, the random part as db_temp_open makes it */
static int is_temp_name(const char *name) {
  size_t n = strlen(name);
  if (n < 14 || strcmp(name + n - 4, ".tmp") != 0 || name[n - 13] != '.') return 0;
  for (size_t i = n - 12; i < n - 4; i++)
    if (!((name[i] >= 'a' && name[i] <= 'z') || (name[i] >= '0' && name[i] <= '9'))) return 0;
  return 1;
}

static void sweep_temps(int dirfd, int depth) {
  DIR *d = fdopendir(dirfd);
  if (!d) { close(dirfd); return; }
  struct dirent *e;
  while ((e = readdir(d)) != NULL) {
    if (!strcmp(e->d_name, ".") || !strcmp(e->d_name, "..")) continue;
    struct stat st;
    if (fstatat(dirfd, e->d_name, &st, AT_SYMLINK_NOFOLLOW) != 0) continue;
    if (S_ISDIR(st.st_mode) && depth < SWEEP_DEPTH) {
      int sub = openat(dirfd, e->d_name, O_RDONLY | O_DIRECTORY | O_NOFOLLOW | O_CLOEXEC);
      if (sub >= 0) sweep_temps(sub, depth + 1);
    } else if (S_ISREG(st.st_mode) && is_temp_name(e->d_name)) {
      unlinkat(dirfd, e->d_name, 0);
    }
  }
  closedir(d);
}

static void sweep_if_alone(const char *dir, int fd) {
  if (lock_sweep(fd, F_WRLCK, F_OFD_SETLK) == 0) {
    if (!others_hold_frames(fd)) {
      int dfd = open(dir, O_RDONLY | O_DIRECTORY | O_CLOEXEC);
      if (dfd >= 0) sweep_temps(dfd, 0);
    }
    lock_sweep(fd, F_RDLCK, F_OFD_SETLK); /* downgraded in place: never unlocked in between */
  } else {
    lock_sweep(fd, F_RDLCK, F_OFD_SETLKW); /* waits only while another bake sweeps */
  }
}

daybake_status db_folder_lock(const char *dir, int first, int last, int *fd_out, daybake_error *err) {
  *fd_out = -1;
  char path[4200];
  int n = snprintf(path, sizeof path, "%s/%s", dir, DB_LOCK_NAME);
  if (n < 0 || (size_t)n >= sizeof path) return db_fail(err, DAYBAKE_E_INVALID, "%s: path too long", dir);
  for (int attempt = 0; attempt < 16; attempt++) {
    int fd = open(path, O_RDWR | O_CREAT | O_NOFOLLOW | O_CLOEXEC | O_NONBLOCK, 0666);
    if (fd < 0) return db_fail(err, DAYBAKE_E_IO, "%s: cannot create the lock file: %s", path, strerror(errno));
    struct stat st, now;
    if (fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
      close(fd);
      return db_fail(err, DAYBAKE_E_IO, "%s: the lock file is not a regular file (refused)", path);
    }
    struct flock fl;
    if (lock_range(fd, F_WRLCK, first, last, F_OFD_SETLK, &fl) != 0) {
      int e = errno;
      char pid[LOCK_SLOT + 1] = "";
      if ((e == EAGAIN || e == EACCES) && lock_range(fd, F_WRLCK, first, last, F_OFD_GETLK, &fl) == 0 &&
          fl.l_type != F_UNLCK) {
        ssize_t got = pread(fd, pid, LOCK_SLOT, fl.l_start);
        pid[got > 0 ? got : 0] = 0;
        pid[strcspn(pid, " \r\n")] = 0;
      }
      close(fd);
      if (e != EAGAIN && e != EACCES) return db_fail(err, DAYBAKE_E_IO, "%s: cannot lock: %s", path, strerror(e));
      return db_fail(err, DAYBAKE_E_IO,
                     "%s: another bake (process %s) is writing frames %d:%d or some of them into this folder; "
                     "wait for it or choose another --out", dir, pid[0] ? pid : "of unknown id", first, last);
    }
    if (stat(path, &now) != 0 || now.st_ino != st.st_ino || now.st_dev != st.st_dev) {
      close(fd); /* removed by its last holder after we opened it: lock the new one */
      continue;
    }
    char pid[LOCK_SLOT + 1];
    snprintf(pid, sizeof pid, "%-15ld\n", (long)getpid());
    if (pwrite(fd, pid, LOCK_SLOT, (off_t)first * LOCK_SLOT) != LOCK_SLOT) {
      /* the lock holds anyway; only the message a refused bake prints loses the id */
    }
    sweep_if_alone(dir, fd);
    *fd_out = fd;
    return DAYBAKE_OK;
  }
  return db_fail(err, DAYBAKE_E_IO, "%s: the lock file keeps being replaced", path);
}

void db_folder_unlock(const char *dir, int fd, int remove_file) {
  if (fd < 0) return;
  struct flock fl;
  if (remove_file && lock_range(fd, F_WRLCK, 0, -1, F_OFD_SETLK, &fl) == 0) {
    char path[4200];
    snprintf(path, sizeof path, "%s/%s", dir, DB_LOCK_NAME);
    unlink(path); /* still locked whole: nobody else holds a part of it */
  }
  close(fd);
}
