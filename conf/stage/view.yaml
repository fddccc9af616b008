# An interactive 3-D replay of one plan's trajectory in the browser (viser, served on
# render.host:render.port; its web client ships in the wheel). Parameters: the `render:` section.
name: view
