# cmake -DEXE=<microdome> -DOUT=<microdome.1> [-DHELP2MAN=<help2man>] -P ManPage.cmake
# Writes the microdome(1) man page from `microdome --help`: with help2man when it is installed, else
# with the small generator below (the same sections: NAME, SYNOPSIS, DESCRIPTION, then the help).
cmake_minimum_required(VERSION 3.25)
if(HELP2MAN)
  execute_process(COMMAND ${HELP2MAN} --no-info --section=1 --source=MicroDome
                          "--name=microscale reflectance and normals (headless)" --output=${OUT} ${EXE}
                  RESULT_VARIABLE rc ERROR_VARIABLE err)
  if(rc EQUAL 0)
    return()
  endif()
  message(WARNING "help2man failed (${rc}: ${err}); writing the man page with the built-in generator")
endif()
execute_process(COMMAND ${EXE} --help OUTPUT_VARIABLE help RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "${EXE} --help exited ${rc}")
endif()
execute_process(COMMAND ${EXE} --version OUTPUT_VARIABLE version OUTPUT_STRIP_TRAILING_WHITESPACE)
string(REGEX REPLACE "^[^ ]+ " "" version "${version}")
string(TIMESTAMP date "%B %Y" UTC)
# roff: a backslash is written \e; a line starting with . or ' is protected with \&.
string(REPLACE "\\" "\\e" help "${help}")
string(REGEX REPLACE "(^|\n)([.'])" "\\1\\\\&\\2" help "${help}")
file(WRITE ${OUT}
".TH MICRODOME \"1\" \"${date}\" \"microdome ${version}\" \"User Commands\"\n"
".SH NAME\nmicrodome \\- microscale reflectance and normals (headless)\n"
".SH SYNOPSIS\n.B microdome\n\\fI<command>\\fR [\\fIoptions\\fR]\n.br\n.B microdome\n\\fI<command>\\fR \\fB\\-\\-help\\fR\n"
".SH DESCRIPTION\n.nf\n${help}.fi\n"
".SH \"SEE ALSO\"\nEach command's options: \\fBmicrodome\\fR \\fI<command>\\fR \\fB\\-\\-help\\fR.\n")
