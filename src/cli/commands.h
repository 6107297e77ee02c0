/* The CLI's subcommands. Each parses its own arguments, prints its own errors (the library never
 * prints) and returns the process exit code. */
#ifndef DAYBAKE_CLI_COMMANDS_H
#define DAYBAKE_CLI_COMMANDS_H

int cmd_bake(int argc, char **argv);   /* cmd_bake.c */
int cmd_sun(int argc, char **argv);    /* cmd_sun.c */
int cmd_shade(int argc, char **argv);  /* cmd_shade.c */
int cmd_verify(int argc, char **argv); /* cmd_verify.c */
int cmd_bench(int argc, char **argv);  /* cmd_bench.c */
int cmd_plan(int argc, char **argv);   /* cmd_plan.c */
int cmd_merge(int argc, char **argv);  /* cmd_plan.c */

/* argv[0] of the process, for commands that name the program (plan). */
extern const char *cli_program;

/* Prints "daybake: " + message to stderr. */
void cli_error(const char *fmt, ...)
#if defined(__GNUC__)
  __attribute__((format(printf, 1, 2)))
#endif
  ;

/* Parses a whole string as a finite double / int; 0 on success, -1 otherwise. */
int cli_parse_double(const char *text, double *out);
int cli_parse_int(const char *text, int *out);

#endif
