/* -o FILE for the commands that write data: complete or not at all.  A regular file is
 * written to a temporary sibling and renamed over FILE at the end (removed if the
 * command fails or is killed by a signal); a symbolic link is followed to its target
 * (the link stays); a FIFO or a device is written straight into. */
#ifndef SPT_CLI_OUTPUT_H
#define SPT_CLI_OUTPUT_H

#include <stdio.h>

typedef struct {
    FILE *f;            /* where the command writes: stdout, the temporary file, or FILE */
    const char *name;   /* the -o argument, for messages (NULL or "-": stdout) */
    const char *target; /* the file written: name, or its link's target */
    char *resolved;     /* the link's target (malloc'ed), or NULL */
    int direct;         /* FILE is a FIFO or a device: written in place */
} cli_output;

/* Open the output for -o path (NULL or "-": stdout).  EXIT_OK, or EXIT_USAGE after a
 * message (a dangling link, a folder that cannot be written). */
int cli_output_open(cli_output *out, const char *path);
/* Finish: flush stdout, or close a FIFO or device, or sync the temporary file and
 * rename it over the target.  rc is returned when all that succeeds, else EXIT_USAGE
 * after a message (the temporary file removed). */
int cli_output_commit(cli_output *out, int rc);
/* Give up: close and remove the temporary file (the target stays as it was). */
void cli_output_abort(cli_output *out);

#endif
