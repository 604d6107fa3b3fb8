target_sources(navspace PRIVATE)
